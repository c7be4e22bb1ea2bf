#include "replay_buffer.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace auvlab::learning {

PrioritizedReplay::PrioritizedReplay(std::size_t capacity, int obs_dim, int action_params, double alpha,
                                     std::uint64_t seed, int state_dim)
    : capacity_(capacity),
      obs_dim_(obs_dim),
      params_(action_params),
      state_dim_(state_dim),
      alpha_(alpha),
      obs_(capacity * static_cast<std::size_t>(obs_dim)),
      next_obs_(capacity * static_cast<std::size_t>(obs_dim)),
      params_data_(capacity * static_cast<std::size_t>(action_params)),
      reward_(capacity),
      discount_(capacity),
      state_(capacity * static_cast<std::size_t>(state_dim)),
      next_state_(capacity * static_cast<std::size_t>(state_dim)),
      discrete_(capacity),
      overridden_(capacity),
      tree_(capacity),
      rng_(seed) {}

void PrioritizedReplay::add(const std::vector<double>& obs, int d, const double* c, double reward,
                            const std::vector<double>& next_obs, double discount, const float* state,
                            const float* next_state, bool overridden) {
  const std::size_t i = next_;
  const std::size_t o = i * static_cast<std::size_t>(obs_dim_);
  for (int k = 0; k < obs_dim_; ++k) {
    obs_[o + static_cast<std::size_t>(k)] = static_cast<float>(obs[static_cast<std::size_t>(k)]);
    next_obs_[o + static_cast<std::size_t>(k)] = static_cast<float>(next_obs[static_cast<std::size_t>(k)]);
  }
  for (int k = 0; k < params_; ++k)
    params_data_[i * static_cast<std::size_t>(params_) + static_cast<std::size_t>(k)] =
        static_cast<float>(c[k]);
  reward_[i] = static_cast<float>(reward);
  discount_[i] = static_cast<float>(discount);
  discrete_[i] = d;
  overridden_[i] = overridden ? 1 : 0;
  if (state_dim_ > 0) {
    if (!state || !next_state) throw std::logic_error("replay: a transition without its recurrent state");
    const auto sd = static_cast<std::size_t>(state_dim_);
    std::copy_n(state, sd, state_.begin() + static_cast<std::ptrdiff_t>(i * sd));
    std::copy_n(next_state, sd, next_state_.begin() + static_cast<std::ptrdiff_t>(i * sd));
  }
  tree_.set(i, tree_.maxPriority());  // new transitions at the largest priority seen
  next_ = (next_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
}

ReplayBatch PrioritizedReplay::sample(std::size_t batch, double beta) {
  if (size_ == 0) throw std::logic_error("sampling an empty replay buffer");
  ReplayBatch b;
  b.indices.resize(batch);
  const double total = tree_.total();
  const double segment = total / static_cast<double>(batch);
  double max_weight = 0.0;
  std::vector<double> w(batch);
  for (std::size_t j = 0; j < batch; ++j) {
    std::size_t i = tree_.find((static_cast<double>(j) + rng_.uniform()) * segment);
    if (i >= size_) i = rng_.below(size_);  // (only while the tree's tail is empty)
    b.indices[j] = i;
    const double p = tree_.priority(i) / total;
    w[j] = std::pow(static_cast<double>(size_) * p, -beta);
    max_weight = std::max(max_weight, w[j]);
  }
  const std::size_t od = static_cast<std::size_t>(obs_dim_), pd = static_cast<std::size_t>(params_);
  b.obs.resize(batch * od);
  b.next_obs.resize(batch * od);
  b.action_params.resize(batch * pd);
  b.reward.resize(batch);
  b.discount.resize(batch);
  b.weights.resize(batch);
  b.discrete.resize(batch);
  b.overridden.resize(batch);
  const auto sd = static_cast<std::size_t>(state_dim_);
  b.state.resize(batch * sd);
  b.next_state.resize(batch * sd);
  for (std::size_t j = 0; j < batch; ++j) {
    const std::size_t i = b.indices[j];
    std::copy_n(obs_.begin() + static_cast<std::ptrdiff_t>(i * od), od,
                b.obs.begin() + static_cast<std::ptrdiff_t>(j * od));
    std::copy_n(next_obs_.begin() + static_cast<std::ptrdiff_t>(i * od), od,
                b.next_obs.begin() + static_cast<std::ptrdiff_t>(j * od));
    std::copy_n(params_data_.begin() + static_cast<std::ptrdiff_t>(i * pd), pd,
                b.action_params.begin() + static_cast<std::ptrdiff_t>(j * pd));
    b.reward[j] = reward_[i];
    b.discount[j] = discount_[i];
    b.discrete[j] = discrete_[i];
    b.overridden[j] = overridden_[i];
    std::copy_n(state_.begin() + static_cast<std::ptrdiff_t>(i * sd), sd,
                b.state.begin() + static_cast<std::ptrdiff_t>(j * sd));
    std::copy_n(next_state_.begin() + static_cast<std::ptrdiff_t>(i * sd), sd,
                b.next_state.begin() + static_cast<std::ptrdiff_t>(j * sd));
    b.weights[j] = static_cast<float>(w[j] / max_weight);
  }
  return b;
}

void PrioritizedReplay::updatePriorities(const std::vector<std::size_t>& indices,
                                         const std::vector<float>& td) {
  for (std::size_t j = 0; j < indices.size(); ++j)
    tree_.set(indices[j], std::pow(std::abs(static_cast<double>(td[j])) + 1e-6, alpha_));
}

namespace {
template <class T>
void writeVec(std::ofstream& out, const std::vector<T>& v) {
  const std::uint64_t n = v.size();
  out.write(reinterpret_cast<const char*>(&n), sizeof n);
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}
template <class T>
void readVec(std::ifstream& in, std::vector<T>& v) {
  std::uint64_t n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  if (n != v.size()) throw std::runtime_error("replay checkpoint does not match the buffer's shape");
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}
}  // namespace

namespace {
constexpr char kMagic[8] = {'A', 'U', 'V', 'L', 'R', 'P', 'L', 'Y'};
constexpr std::uint64_t kVersion = 3;

/// The first `rows` rows of `width` values: a buffer that is not full stores only what it holds.
template <class T>
void writeRows(std::ofstream& out, const std::vector<T>& v, std::size_t rows, std::size_t width) {
  const std::uint64_t n = rows * width;
  out.write(reinterpret_cast<const char*>(&n), sizeof n);
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}
template <class T>
void readRows(std::ifstream& in, std::vector<T>& v, std::size_t rows, std::size_t width) {
  std::uint64_t n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  if (n != rows * width || n > v.size())
    throw std::runtime_error("replay checkpoint does not match the buffer's shape");
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}
}  // namespace

void PrioritizedReplay::save(const std::string& file) const {
  // Version 2: a magic, the sizes, then only the rows the buffer holds (a version 1 file held the whole
  // capacity: 0.6 GB at M = 200,000 with stored recurrent state, however few transitions there were).
  // Version 3 adds the override flags.
  std::ofstream out(file, std::ios::binary);
  out.write(kMagic, sizeof kMagic);
  const std::uint64_t header[7] = {kVersion,
                                   capacity_,
                                   next_,
                                   size_,
                                   static_cast<std::uint64_t>(obs_dim_),
                                   static_cast<std::uint64_t>(params_),
                                   static_cast<std::uint64_t>(state_dim_)};
  out.write(reinterpret_cast<const char*>(header), sizeof header);
  forEachColumn(*this, kVersion,
                [&](const auto& column, std::size_t width) { writeRows(out, column, size_, width); });
  writeTail(out);
  if (out) out.close();  // a full disk may show only when the last buffer is flushed
  if (!out) throw std::runtime_error("cannot write replay checkpoint " + file + ": " + std::strerror(errno));
}

void PrioritizedReplay::writeTail(std::ofstream& out) const {
  writeVec(out, tree_.nodes());
  const double max_priority = tree_.maxPriority();
  out.write(reinterpret_cast<const char*>(&max_priority), sizeof max_priority);
  const std::string rng = rng_.serialize();
  const std::uint64_t len = rng.size();
  out.write(reinterpret_cast<const char*>(&len), sizeof len);
  out.write(rng.data(), static_cast<std::streamsize>(len));
}

void PrioritizedReplay::readTail(std::ifstream& in, const std::string& file) {
  std::vector<double> nodes(tree_.nodes().size());
  readVec(in, nodes);
  double max_priority = 1.0;
  in.read(reinterpret_cast<char*>(&max_priority), sizeof max_priority);
  std::uint64_t len = 0;
  in.read(reinterpret_cast<char*>(&len), sizeof len);
  if (!in || len > 1000000) throw std::runtime_error("truncated replay checkpoint " + file);
  std::string rng(len, '\0');
  in.read(rng.data(), static_cast<std::streamsize>(len));
  if (!in) throw std::runtime_error("truncated replay checkpoint " + file);
  tree_.restore(std::move(nodes), max_priority);
  rng_.deserialize(rng);
}

void PrioritizedReplay::load(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read replay checkpoint " + file);
  char magic[sizeof kMagic] = {};
  in.read(magic, sizeof magic);
  if (!std::equal(magic, magic + sizeof magic, kMagic)) {
    in.seekg(0);
    loadVersion1(in, file);
    return;
  }
  std::uint64_t header[7] = {};
  in.read(reinterpret_cast<char*>(header), sizeof header);
  const std::uint64_t version = header[0];
  if (!in || version < 2 || version > kVersion)
    throw std::runtime_error("replay checkpoint " + file + ": unknown version");
  if (header[1] != capacity_ || header[4] != static_cast<std::uint64_t>(obs_dim_) ||
      header[5] != static_cast<std::uint64_t>(params_) ||
      header[6] != static_cast<std::uint64_t>(state_dim_) || header[3] > capacity_ || header[2] >= capacity_)
    throw std::runtime_error("replay checkpoint " + file +
                             " has another capacity, observation, action or recurrent state size");
  const std::size_t rows = header[3];
  std::fill(overridden_.begin(), overridden_.end(), std::uint8_t{0});  // what a version 2 file lacks
  forEachColumn(*this, version, [&](auto& column, std::size_t width) { readRows(in, column, rows, width); });
  readTail(in, file);
  next_ = header[2];
  size_ = rows;
}

void PrioritizedReplay::loadVersion1(std::ifstream& in, const std::string& file) {
  std::uint64_t header[4];
  in.read(reinterpret_cast<char*>(header), sizeof header);
  if (header[0] != capacity_ || header[3] != static_cast<std::uint64_t>(obs_dim_))
    throw std::runtime_error("replay checkpoint has another capacity or observation size");
  readVec(in, obs_);
  readVec(in, next_obs_);
  readVec(in, params_data_);
  readVec(in, reward_);
  readVec(in, discount_);
  readVec(in, discrete_);
  if (state_dim_ > 0) {
    readVec(in, state_);
    readVec(in, next_state_);
  }
  readTail(in, file);
  next_ = header[1];
  size_ = header[2];
}

}  // namespace auvlab::learning
