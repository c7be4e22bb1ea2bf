#include "torch_learner.h"

#include <ATen/CPUGeneratorImpl.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "auvlab/common/error.h"
#include "auvlab/common/loaded_library.h"
#include "auvlab/env/observation.h"
#include "caching_cpu_allocator.h"
#include "checked_save.h"
#include "update_schedule.h"

namespace auvlab::learning {
namespace fs = std::filesystem;

double EpsilonSchedule::at(long steps) const {
  const double floor = std::min(min, start);
  return floor + (start - floor) * std::exp(-decay * static_cast<double>(steps));
}

torch::nn::Sequential mlp(int64_t in, const std::vector<int64_t>& hidden, int64_t out) {
  torch::nn::Sequential net;
  int64_t width = in;
  for (int64_t h : hidden) {
    net->push_back(torch::nn::Linear(width, h));
    net->push_back(torch::nn::ReLU());
    width = h;
  }
  net->push_back(torch::nn::Linear(width, out));
  return net;
}

void softUpdate(torch::nn::Module& target, const torch::nn::Module& online, double tau) {
  torch::NoGradGuard guard;
  auto dst = target.parameters(), src = online.parameters();
  for (std::size_t i = 0; i < dst.size(); ++i) dst[i].lerp_(src[i], tau);
}

void hardUpdate(torch::nn::Module& target, const torch::nn::Module& online) {
  torch::NoGradGuard guard;
  auto dst = target.parameters(), src = online.parameters();
  for (std::size_t i = 0; i < dst.size(); ++i) dst[i].copy_(src[i]);
}

void saveNetworks(const std::string& file, const NamedModules& modules) {
  torch::serialize::OutputArchive nets;
  for (const auto& [name, m] : modules) {
    torch::serialize::OutputArchive sub;
    m->save(sub);
    nets.write(name, sub);
  }
  saveCheckedFile(file, [&](std::ostream& out) { nets.save_to(out); });
}

namespace {
/// The first parameter or buffer of `m` that `archive` lacks or holds in another shape, described; empty
/// when every one matches. Torch's loading takes the stored shape (set_), so a checkpoint of the same
/// learner built with other widths or groups would load and compute nonsense.
std::string shapeMismatch(torch::serialize::InputArchive& archive, const torch::nn::Module& m,
                          const std::string& prefix) {
  auto check = [&](const std::string& key, const torch::Tensor& here, bool buffer) -> std::string {
    torch::Tensor stored;
    if (!archive.try_read(key, stored, buffer)) return prefix + key + " is not in the checkpoint";
    if (stored.sizes() == here.sizes()) return {};
    return prefix + key + " is " + c10::str(stored.sizes()) + " in the checkpoint, " +
           c10::str(here.sizes()) + " here";
  };
  for (const auto& p : m.named_parameters(false))
    if (std::string bad = check(p.key(), p.value(), false); !bad.empty()) return bad;
  for (const auto& b : m.named_buffers(false))
    if (std::string bad = check(b.key(), b.value(), true); !bad.empty()) return bad;
  for (const auto& child : m.named_children()) {
    torch::serialize::InputArchive sub;
    if (!archive.try_read(child.key(), sub)) return prefix + child.key() + " is not in the checkpoint";
    if (std::string bad = shapeMismatch(sub, *child.value(), prefix + child.key() + "."); !bad.empty())
      return bad;
  }
  return {};
}

/// The parameters whose value in the checkpoint's learner.json differs from this learner's, listed.
std::string differingParams(const nlohmann::json& stored, const std::map<std::string, std::string>& here) {
  std::string out;
  for (const auto& [key, value] : here) {
    const std::string then = !stored.contains(key)     ? "(not recorded)"
                             : stored[key].is_string() ? stored[key].get<std::string>()
                                                       : stored[key].dump();
    if (then != value) out += (out.empty() ? "" : ", ") + key + " " + then + " there, " + value + " here";
  }
  return out;
}
}  // namespace

void loadNetworks(const std::string& file, const NamedModules& modules, const std::string& params_hint) {
  torch::serialize::InputArchive nets;
  nets.load_from(file);
  std::vector<torch::serialize::InputArchive> subs(modules.size());
  for (std::size_t i = 0; i < modules.size(); ++i) {
    const auto& [name, m] = modules[i];
    std::string bad = nets.try_read(name, subs[i]) ? shapeMismatch(subs[i], *m, name + ".")
                                                   : name + " is not in the checkpoint";
    if (!bad.empty())
      throw ConfigError(SourceLocation{file},
                        "not a checkpoint of this network: " + bad +
                            (params_hint.empty() ? "" : " (parameters: " + params_hint + ")"));
  }
  for (std::size_t i = 0; i < modules.size(); ++i) modules[i].second->load(subs[i]);
}

void saveTorchGenerator(const at::Generator& generator, const std::string& file) {
  saveCheckedFile(file, [&](std::ostream& out) { torch::save(generator.get_state(), out); });
}

void loadTorchGenerator(at::Generator& generator, const std::string& file) {
  torch::Tensor state;
  torch::load(state, file);
  generator.set_state(state);
}

SeededInit::SeededInit(std::uint64_t seed) : default_(at::detail::getDefaultCPUGenerator()) {
  std::lock_guard<std::mutex> lock(default_.mutex());
  default_.set_current_seed(seed);
}

at::Generator SeededInit::continuation() {
  // A copy of the seeded stream as it stands after initialization, the learner's own from here (the
  // stream the learner drew from when learners seeded the default generator for good, so seeded runs
  // are unchanged), copied field by field as CPUGeneratorImpl::clone_impl() does: LibTorch 1.13's
  // Generator::clone() leaks the copy (it increments the refcount but not the weak count; LeakSanitizer,
  // test_dhea_update). The default generator is not put back afterwards (nothing draws from it).
  std::lock_guard<std::mutex> lock(default_.mutex());
  auto* from = default_.get<at::CPUGeneratorImpl>();
  at::Generator copy = at::make_generator<at::CPUGeneratorImpl>();
  auto* to = copy.get<at::CPUGeneratorImpl>();
  to->set_engine(from->engine());
  to->set_next_float_normal_sample(from->next_float_normal_sample());
  to->set_next_double_normal_sample(from->next_double_normal_sample());
  return copy;
}

void clipGradients(torch::nn::Module& module, double max_norm) {
  if (max_norm > 0) torch::nn::utils::clip_grad_norm_(module.parameters(), max_norm);
}

TorchLearner::TorchLearner(std::string name, const ObservationLayout& layout, const ParamSet& given,
                           long seed, long threads, std::vector<std::string> stat_keys)
    : name_(std::move(name)),
      obs_dim_(layout.dim()),
      seed_(seed),
      threads_(threads),
      // buildSeeded() replaces it with the continuation of the initialization's stream.
      generator_(at::make_generator<at::CPUGeneratorImpl>(static_cast<std::uint64_t>(seed))),
      param_values_(given.values()),
      stat_keys_(std::move(stat_keys)) {
  useCachingCpuAllocator();  // the many small tensors of an update (caching_cpu_allocator.h)
  reseedExploration(name_ + "/explore");
}

void TorchLearner::reseedExploration(const std::string& stream) {
  rng_.reseed(Rng::derive(static_cast<std::uint64_t>(seed_), stream));
}

void TorchLearner::addOptimizer(const std::string& name, torch::optim::Optimizer& opt) {
  optimizers_.push_back({name + ".pt",
                         [&opt](const std::string& f) {
                           saveCheckedFile(f, [&](std::ostream& out) { torch::save(opt, out); });
                         },
                         [&opt](const std::string& f) { torch::load(opt, f); }});
}

void TorchLearner::addOptimizer(const std::string& name, FlatAdam& opt) {
  optimizers_.push_back({name + ".pt", [&opt](const std::string& f) { opt.save(f); },
                         [&opt](const std::string& f) { opt.load(f); }});
}

void TorchLearner::applyComputeSettings() const {
  setComputeThreads(static_cast<int>(threads_));
}

void TorchLearner::beginEpisode(std::uint64_t) {
  stats_.clear();
}

void TorchLearner::addStat(const std::string& key, double value) {
  auto& [sum, n] = stats_[key];
  sum += value;
  ++n;
}

LearnerStats TorchLearner::episodeStats() {
  LearnerStats s;
  for (const auto& key : stat_keys_) {
    const auto it = stats_.find(key);
    s[key] = it == stats_.end() ? 0.0 : it->second.first / static_cast<double>(it->second.second);
  }
  s["updates_total"] = static_cast<double>(updates_);
  return s;
}

torch::Tensor TorchLearner::observationTensor(std::span<const double> obs) const {
  std::vector<float> f(obs.begin(), obs.end());
  return torch::from_blob(f.data(), {1, static_cast<int64_t>(f.size())}, torch::kFloat32).clone();
}

void setComputeThreads(int n) {
  torch::set_num_threads(n);
  // Debian's LibTorch uses OpenBLAS through libblas.so.3; its thread count is set through
  // libopenblas.so.0 (already loaded with torch). Another BLAS: nothing to pin.
  using SetThreads = void (*)(int);
  if (auto set =
          reinterpret_cast<SetThreads>(loadedLibrarySymbol("libopenblas.so.0", "openblas_set_num_threads")))
    set(n);
}

torch::Tensor invertedGradient(const torch::Tensor& dobjective_dp, const torch::Tensor& p) {
  const torch::Tensor value = p.detach();
  if (dobjective_dp.scalar_type() != torch::kFloat32 || value.scalar_type() != torch::kFloat32 ||
      dobjective_dp.sizes() != value.sizes())
    return -dobjective_dp * torch::where(dobjective_dp > 0, (1.0 - value) / 2.0, (value + 1.0) / 2.0);
  // The same operations as one loop (the halvings are exact, so each element rounds as the ops do).
  const torch::Tensor g = dobjective_dp.contiguous(), v = value.contiguous();
  torch::Tensor out = torch::empty(g.sizes());
  const float *G = g.data_ptr<float>(), *V = v.data_ptr<float>();
  float* O = out.data_ptr<float>();
  for (int64_t i = 0; i < g.numel(); ++i)
    O[i] = -G[i] * (G[i] > 0.0f ? (1.0f - V[i]) / 2.0f : (V[i] + 1.0f) / 2.0f);
  return out;
}

torch::Tensor tdLossGradient(const torch::Tensor& td, const torch::Tensor& w) {
  TORCH_CHECK(td.dim() == 1 && td.sizes() == w.sizes() && td.scalar_type() == torch::kFloat32 &&
                  w.scalar_type() == torch::kFloat32,
              "tdLossGradient: td and w must be float32 [B]");
  const torch::Tensor t = td.detach().contiguous(), wc = w.detach().contiguous();
  torch::Tensor dq = torch::empty(t.sizes());
  const float *T = t.data_ptr<float>(), *W = wc.data_ptr<float>();
  float* dQ = dq.data_ptr<float>();
  const int64_t B = t.numel();
  const float mean_grad = 1.0f / static_cast<float>(B);  // mean's backward
  for (int64_t b = 0; b < B; ++b)
    dQ[b] = -((mean_grad * W[b]) * (2.0f * T[b]));  // w's product, pow's 2 td, then y - q's negation
  return dq;
}

torch::Tensor maskParameters(const torch::Tensor& c, const torch::Tensor& d) {
  const int64_t P = c.size(1), B = c.size(0);
  if ((torch::GradMode::is_enabled() && c.requires_grad()) || c.scalar_type() != torch::kFloat32)
    return c * torch::one_hot(d, P + 1).narrow(1, 0, P).to(c.dtype());
  // Without a gradient to carry, a copy of one column per row (one_hot and its casts were four ops).
  const torch::Tensor src = c.contiguous(), pick = d.to(torch::kInt64).contiguous();
  torch::Tensor out = torch::zeros({B, P});
  const float* C = src.data_ptr<float>();
  const int64_t* D = pick.data_ptr<int64_t>();
  float* O = out.data_ptr<float>();
  for (int64_t j = 0; j < B; ++j)
    if (D[j] < P) O[j * P + D[j]] = C[j * P + D[j]];
  return out;
}

torch::Tensor rows(const std::vector<float>& data, int64_t n, int64_t cols) {
  return torch::from_blob(const_cast<float*>(data.data()), {n, cols}, torch::kFloat32).clone();
}

void TorchLearner::checkFinite(const std::string& what, double value) const {
  if (!std::isfinite(value))
    throw std::runtime_error(name_ + ": non-finite " + what + " at update " + std::to_string(updates_));
}

void ensureFinite(const std::string& owner, const NamedModules& modules) {
  torch::NoGradGuard guard;
  for (const auto& [name, m] : modules)
    for (const auto& p : m->named_parameters())
      if (!torch::isfinite(p.value()).all().item<bool>())
        throw std::runtime_error(owner + ": non-finite parameter " + name + "." + p.key() +
                                 "; not writing a checkpoint of it");
}

void TorchLearner::save(const std::string& dir) const {
  ensureFinite(name_, modules_);
  fs::create_directories(dir);
  saveNetworks(dir + "/networks.pt", modules_);
  for (const auto& opt : optimizers_) opt.save(dir + "/" + opt.file);
  saveTorchGenerator(generator_, dir + "/torch_rng.pt");
  saveExtra(dir);
  nlohmann::json state = {{"learner", name_},
                          {"env_steps", env_steps_},
                          {"updates", updates_},
                          {"rng", rng_.serialize()},
                          {"params", param_values_}};
  for (const auto& [key, counter] : counters_) state[key] = *counter;
  writeCheckedFile(dir + "/learner.json", state.dump(2) + "\n");
}

void TorchLearner::load(const std::string& dir) {
  // Checked before anything is read, so a checkpoint of another learner (or of an auvlab before one of
  // these files) leaves this one as it was.
  std::vector<std::string> files = {"networks.pt", "torch_rng.pt", "learner.json"};
  for (const auto& opt : optimizers_) files.push_back(opt.file);
  for (const auto& f : files)
    if (!fs::exists(dir + "/" + f))
      throw std::runtime_error(dir + ": no " + f + " (not a checkpoint of " + name_ + "; retrain)");
  std::ifstream in(dir + "/learner.json");
  const nlohmann::json state = nlohmann::json::parse(in);
  loadNetworks(dir + "/networks.pt", modules_,
               differingParams(state.value("params", nlohmann::json::object()), param_values_));
  networksLoaded();
  for (const auto& opt : optimizers_) opt.load(dir + "/" + opt.file);
  loadTorchGenerator(generator_, dir + "/torch_rng.pt");
  loadExtra(dir);
  env_steps_ = state["env_steps"].get<long>();
  updates_ = state["updates"].get<long>();
  for (const auto& [key, counter] : counters_) *counter = state.value(key, 0L);
  rng_.deserialize(state["rng"].get<std::string>());
}

}  // namespace auvlab::learning
