#include "auvlab/plugin_api/params.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace auvlab {

namespace {
std::string number(double v) {
  std::ostringstream os;
  os.precision(15);
  os << v;
  return os.str();
}
}  // namespace

ParamDecl ParamDecl::real(std::string name, double def, double lo, double hi, std::string doc) {
  return {std::move(name), Type::Real, number(def), lo, hi, {}, std::move(doc)};
}
ParamDecl ParamDecl::integer(std::string name, long def, long lo, long hi, std::string doc) {
  return {std::move(name),         Type::Int, std::to_string(def), static_cast<double>(lo),
          static_cast<double>(hi), {},        std::move(doc)};
}
ParamDecl ParamDecl::flag(std::string name, bool def, std::string doc) {
  return {std::move(name), Type::Bool, def ? "true" : "false", 0, 1, {}, std::move(doc)};
}
ParamDecl ParamDecl::text(std::string name, std::string def, std::vector<std::string> choices,
                          std::string doc) {
  return {std::move(name), Type::String, std::move(def), 0, 0, std::move(choices), std::move(doc)};
}

const char* ParamDecl::typeName() const {
  switch (type) {
    case Type::Real:
      return "real";
    case Type::Int:
      return "int";
    case Type::Bool:
      return "bool";
    case Type::String:
      return "string";
  }
  return "?";
}

ParamSet::ParamSet(const std::vector<ParamDecl>& decls, const std::vector<ParamValue>& given,
                   const std::string& owner) {
  for (const auto& d : decls) values_[d.name] = d.default_value;
  for (const auto& g : given) {
    auto it = std::find_if(decls.begin(), decls.end(), [&](const ParamDecl& d) { return d.name == g.key; });
    if (it == decls.end()) {
      std::string known;
      for (const auto& d : decls) known += (known.empty() ? "" : ", ") + d.name;
      throw ConfigError(g.where, "unknown parameter '" + g.key + "' for " + owner +
                                     (known.empty() ? " (it has none)" : "; known: " + known));
    }
    const ParamDecl& d = *it;
    std::string value = g.value;
    auto bad = [&](const std::string& why) {
      throw ConfigError(g.where, "parameter '" + g.key + "' of " + owner + ": " + why);
    };
    if (d.type == ParamDecl::Type::Real || d.type == ParamDecl::Type::Int) {
      std::size_t used = 0;
      double v = 0;
      try {
        v = std::stod(value, &used);
      } catch (const std::exception&) {
        bad("expected a number, got '" + value + "'");
      }
      if (used != value.size() || !std::isfinite(v)) bad("expected a number, got '" + value + "'");
      if (d.type == ParamDecl::Type::Int && v != std::floor(v))
        bad("expected an integer, got '" + value + "'");
      if (v < d.min || v > d.max)
        bad("= " + value + " is out of range [" + number(d.min) + ", " + number(d.max) + "]");
    } else if (d.type == ParamDecl::Type::Bool) {
      if (value == "1" || value == "yes" || value == "on") value = "true";
      if (value == "0" || value == "no" || value == "off") value = "false";
      if (value != "true" && value != "false") bad("expected true or false, got '" + value + "'");
    } else if (!d.choices.empty() &&
               std::find(d.choices.begin(), d.choices.end(), value) == d.choices.end()) {
      std::string list;
      for (const auto& c : d.choices) list += (list.empty() ? "" : ", ") + c;
      bad("'" + value + "' is not one of: " + list);
    }
    values_[g.key] = value;
  }
}

const std::string& ParamSet::raw(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw std::logic_error("undeclared parameter '" + name + "'");
  return it->second;
}
double ParamSet::real(const std::string& name) const {
  return std::stod(raw(name));
}
long ParamSet::integer(const std::string& name) const {
  return std::lround(std::stod(raw(name)));
}
bool ParamSet::flag(const std::string& name) const {
  return raw(name) == "true";
}
const std::string& ParamSet::text(const std::string& name) const {
  return raw(name);
}

}  // namespace auvlab
