#include "auvlab/config/params.h"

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
  return {std::move(name), Type::Real, number(def), lo, hi, {}, std::move(doc), {}};
}
ParamDecl ParamDecl::integer(std::string name, long def, long lo, long hi, std::string doc) {
  return {std::move(name),         Type::Int, std::to_string(def), static_cast<double>(lo),
          static_cast<double>(hi), {},        std::move(doc),      {}};
}
ParamDecl ParamDecl::flag(std::string name, bool def, std::string doc) {
  return {std::move(name), Type::Bool, def ? "true" : "false", 0, 1, {}, std::move(doc), {}};
}
ParamDecl ParamDecl::text(std::string name, std::string def, std::vector<std::string> choices,
                          std::string doc) {
  return {std::move(name), Type::String, std::move(def), 0, 0, std::move(choices), std::move(doc), {}};
}

ParamSearch ParamSearch::range(double low, double high, bool log) {
  ParamSearch s;
  s.kind = Kind::Range;
  s.low = low;
  s.high = high;
  s.log = log;
  return s;
}
ParamSearch ParamSearch::among(std::vector<std::string> choices) {
  ParamSearch s;
  s.kind = Kind::Choices;
  s.choices = std::move(choices);
  return s;
}

ParamDecl ParamDecl::searched(ParamSearch space) const {
  auto refuse = [&](const std::string& why) {
    throw std::logic_error("search space of parameter '" + name + "': " + why);
  };
  ParamDecl out = *this;
  if (space.kind == ParamSearch::Kind::None) {
    out.search = {};
    return out;
  }
  const bool numeric = type == Type::Real || type == Type::Int;
  if (space.kind == ParamSearch::Kind::Range) {
    if (!numeric) refuse(std::string("a range, but the parameter is ") + typeName());
    if (!std::isfinite(space.low) || !std::isfinite(space.high) || !(space.low < space.high))
      refuse("[" + number(space.low) + ", " + number(space.high) + "] is not a range (low < high)");
    if (space.low < min || space.high > max)
      refuse("[" + number(space.low) + ", " + number(space.high) + "] is not inside the accepted [" +
             number(min) + ", " + number(max) + "]");
    if (space.log && space.low <= 0) refuse("log-uniform needs low > 0, got " + number(space.low));
    if (type == Type::Int && (space.low != std::floor(space.low) || space.high != std::floor(space.high)))
      refuse("an integer parameter needs whole bounds");
    const double def = std::stod(default_value);
    if (def < space.low || def > space.high)
      refuse("the default " + default_value + " is outside [" + number(space.low) + ", " +
             number(space.high) + "]");
    space.choices.clear();
  } else {
    if (numeric) refuse(std::string("choices, but the parameter is ") + typeName());
    const std::vector<std::string> accepted =
        type == Type::Bool ? std::vector<std::string>{"false", "true"} : choices;
    if (space.choices.empty()) space.choices = accepted;
    for (const auto& c : space.choices) {
      if (std::find(accepted.begin(), accepted.end(), c) == accepted.end())
        refuse("'" + c + "' is not a value it accepts");
      if (std::count(space.choices.begin(), space.choices.end(), c) > 1) refuse("'" + c + "' is given twice");
    }
    if (space.choices.size() < 2) refuse("fewer than two values to search");
    if (std::find(space.choices.begin(), space.choices.end(), default_value) == space.choices.end())
      refuse("the default '" + default_value + "' is not among the values searched");
    space.low = space.high = 0;
    space.log = false;
  }
  out.search = std::move(space);
  return out;
}
ParamDecl ParamDecl::searched(double low, double high, bool log) const {
  return searched(ParamSearch::range(low, high, log));
}
ParamDecl ParamDecl::searchedAmong(std::vector<std::string> values) const {
  return searched(ParamSearch::among(std::move(values)));
}

std::vector<ParamDecl> withSearch(std::vector<ParamDecl> decls,
                                  const std::vector<std::pair<std::string, ParamSearch>>& spaces) {
  for (std::size_t i = 0; i < spaces.size(); ++i) {
    const std::string& name = spaces[i].first;
    for (std::size_t j = 0; j < i; ++j)
      if (spaces[j].first == name)
        throw std::logic_error("search space of parameter '" + name + "' is given twice");
    auto it = std::find_if(decls.begin(), decls.end(), [&](const ParamDecl& d) { return d.name == name; });
    if (it == decls.end())
      throw std::logic_error("search space of parameter '" + name + "': no such parameter is declared");
    *it = it->searched(spaces[i].second);
  }
  return decls;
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
  for (const auto& d : decls) {
    if (d.type != ParamDecl::Type::Real && d.type != ParamDecl::Type::Int) continue;
    try {  // a default that is no number (a plugin's bug) fails where it is read, as std::stod does
      numbers_[d.name] = std::stod(values_[d.name]);
    } catch (const std::exception&) {
    }
  }
}

const std::string& ParamSet::raw(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw std::logic_error("undeclared parameter '" + name + "'");
  return it->second;
}
double ParamSet::real(const std::string& name) const {
  const auto it = numbers_.find(name);
  return it != numbers_.end() ? it->second : std::stod(raw(name));  // not declared a number: as written
}
long ParamSet::integer(const std::string& name) const {
  return std::lround(real(name));
}
bool ParamSet::flag(const std::string& name) const {
  return raw(name) == "true";
}
const std::string& ParamSet::text(const std::string& name) const {
  return raw(name);
}

}  // namespace auvlab
