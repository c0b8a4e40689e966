#include "tseasl/plugin/parameters.hpp"

#include "tseasl/core/error.hpp"

#include <cmath>
#include <sstream>

namespace tseasl::plugin {

const char* toString(ParameterType type) {
  switch (type) {
    case ParameterType::kBool: return "bool";
    case ParameterType::kInt: return "int";
    case ParameterType::kDouble: return "double";
    case ParameterType::kString: return "string";
    case ParameterType::kDoubleList: return "double list";
  }
  return "?";
}

std::string toString(const ParameterValue& value) {
  std::ostringstream out;
  std::visit(
      [&out](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, bool>) {
          out << (v ? "true" : "false");
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
          out << "[";
          for (std::size_t k = 0; k < v.size(); ++k) out << (k ? ", " : "") << v[k];
          out << "]";
        } else {
          out << v;
        }
      },
      value);
  return out.str();
}

namespace {
bool typeMatches(ParameterType type, const ParameterValue& v) {
  switch (type) {
    case ParameterType::kBool: return std::holds_alternative<bool>(v);
    case ParameterType::kInt: return std::holds_alternative<std::int64_t>(v);
    case ParameterType::kDouble:
      return std::holds_alternative<double>(v) || std::holds_alternative<std::int64_t>(v);
    case ParameterType::kString: return std::holds_alternative<std::string>(v);
    case ParameterType::kDoubleList: return std::holds_alternative<std::vector<double>>(v);
  }
  return false;
}

std::vector<double> numbersOf(const ParameterValue& v) {
  if (const auto* d = std::get_if<double>(&v)) return {*d};
  if (const auto* i = std::get_if<std::int64_t>(&v)) return {static_cast<double>(*i)};
  if (const auto* l = std::get_if<std::vector<double>>(&v)) return *l;
  return {};
}
}  // namespace

Status validateParameters(const std::vector<ParameterDescription>& descriptions, const ParameterMap& values) {
  for (const auto& [key, value] : values) {
    const ParameterDescription* desc = nullptr;
    for (const auto& d : descriptions) {
      if (d.name == key) desc = &d;
    }
    if (desc == nullptr) {
      std::ostringstream out;
      out << "unknown parameter '" << key << "'; known parameters: ";
      for (std::size_t k = 0; k < descriptions.size(); ++k) out << (k ? ", " : "") << descriptions[k].name;
      return invalidArgument(out.str());
    }
    if (!typeMatches(desc->type, value)) {
      return invalidArgument("parameter '" + key + "' must be a " + toString(desc->type) + ", got " +
                             toString(value));
    }
    for (const double x : numbersOf(value)) {
      if (!std::isfinite(x)) return invalidArgument("parameter '" + key + "' must be finite");
      if ((desc->min && x < *desc->min) || (desc->max && x > *desc->max)) {
        std::ostringstream out;
        out << "parameter '" << key << "' = " << toString(value) << " is out of range [";
        out << (desc->min ? std::to_string(*desc->min) : "-inf") << ", "
            << (desc->max ? std::to_string(*desc->max) : "inf") << "]";
        return invalidArgument(out.str());
      }
    }
    if (desc->type == ParameterType::kString && !desc->choices.empty()) {
      const auto& s = std::get<std::string>(value);
      bool allowed = false;
      for (const auto& c : desc->choices) allowed = allowed || c == s;
      if (!allowed) {
        std::ostringstream out;
        out << "parameter '" << key << "' = '" << s << "' is not one of: ";
        for (std::size_t k = 0; k < desc->choices.size(); ++k) out << (k ? ", " : "") << desc->choices[k];
        return invalidArgument(out.str());
      }
    }
  }
  return Status::success();
}

ResolvedParameters::ResolvedParameters(const std::vector<ParameterDescription>& descriptions,
                                       const ParameterMap& values) {
  for (const auto& d : descriptions) {
    auto it = values.find(d.name);
    ParameterValue v = it != values.end() ? it->second : d.default_value;
    if (d.type == ParameterType::kDouble) {
      if (const auto* i = std::get_if<std::int64_t>(&v)) v = static_cast<double>(*i);
    }
    values_[d.name] = v;
  }
}

const ParameterValue& ResolvedParameters::find(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw Error("parameter '" + name + "' is not declared");
  return it->second;
}

template <class T>
static const T& getAs(const ParameterValue& v, const std::string& name) {
  if (const auto* p = std::get_if<T>(&v)) return *p;
  throw Error("parameter '" + name + "' has another type");
}

bool ResolvedParameters::getBool(const std::string& name) const {
  return getAs<bool>(find(name), name);
}
std::int64_t ResolvedParameters::getInt(const std::string& name) const {
  return getAs<std::int64_t>(find(name), name);
}
double ResolvedParameters::getDouble(const std::string& name) const {
  return getAs<double>(find(name), name);
}
std::string ResolvedParameters::getString(const std::string& name) const {
  return getAs<std::string>(find(name), name);
}
std::vector<double> ResolvedParameters::getDoubleList(const std::string& name) const {
  return getAs<std::vector<double>>(find(name), name);
}

}  // namespace tseasl::plugin
