#pragma once
// A small argument parser shared by the verbs: --name value, --flag, positionals.
// Unknown options and missing values throw a Usage error that names them.
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace divitor::cli {

class Args {
 public:
  // valueOptions take a value ("--out DIR"); flags do not ("--xml").
  Args(const std::vector<std::string>& args, const std::set<std::string>& valueOptions,
       const std::set<std::string>& flags);
  bool has(const std::string& name) const;
  std::optional<std::string> value(const std::string& name) const;
  std::string required(const std::string& name) const;
  double number(const std::string& name, double fallback) const;
  int integer(const std::string& name, int fallback) const;
  const std::vector<std::string>& positionals() const { return positionals_; }

 private:
  std::map<std::string, std::string> values_;
  std::set<std::string> flags_;
  std::vector<std::string> positionals_;
};

}  // namespace divitor::cli
