#include "cli/args.h"

#include <charconv>
#include <cmath>

#include "core/error/error.h"

namespace divitor::cli {

Args::Args(const std::vector<std::string>& args, const std::set<std::string>& valueOptions,
           const std::set<std::string>& flags) {
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.size() > 2 && a.rfind("--", 0) == 0) {
      std::string name = a.substr(2);
      std::optional<std::string> inlineValue;
      if (const auto eq = name.find('='); eq != std::string::npos) {
        inlineValue = name.substr(eq + 1);
        name = name.substr(0, eq);
      }
      if (valueOptions.count(name)) {
        if (inlineValue) values_[name] = *inlineValue;
        else if (i + 1 < args.size()) values_[name] = args[++i];
        else throwUsage("option --" + name + " needs a value");
      } else if (flags.count(name) && !inlineValue) {
        flags_.insert(name);
      } else {
        throwUsage("unknown option --" + name);
      }
    } else if (a == "-o" && valueOptions.count("out")) {
      if (i + 1 >= args.size()) throwUsage("option -o needs a value");
      values_["out"] = args[++i];
    } else {
      positionals_.push_back(a);
    }
  }
}

bool Args::has(const std::string& name) const { return flags_.count(name) || values_.count(name); }

std::optional<std::string> Args::value(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::string Args::required(const std::string& name) const {
  auto v = value(name);
  if (!v) throwUsage("option --" + name + " is required");
  return *v;
}

double Args::number(const std::string& name, double fallback) const {
  auto v = value(name);
  if (!v) return fallback;
  try {
    size_t used = 0;
    const double d = std::stod(*v, &used);
    if (used != v->size() || !std::isfinite(d)) throw std::invalid_argument("");
    return d;
  } catch (const std::exception&) {
    throwUsage("option --" + name + ": '" + *v + "' is not a number");
  }
}

int Args::integer(const std::string& name, int fallback) const {
  auto v = value(name);
  if (!v) return fallback;
  int out = 0;
  const auto [ptr, ec] = std::from_chars(v->data(), v->data() + v->size(), out);
  if (ec != std::errc() || ptr != v->data() + v->size()) throwUsage("option --" + name + ": '" + *v + "' is not a whole number");
  return out;
}

}  // namespace divitor::cli
