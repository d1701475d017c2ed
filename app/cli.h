#pragma once
// A small argument parser shared by the subcommands: positional arguments, --flag,
// --key VALUE and --key=VALUE, repeatable options, and a generated --help text.
// Errors throw UsageError (exit code 2).
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace decm::app {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  Args(std::string command, std::string synopsis, std::string description);
  // Declare options before parse(). `value` names the argument ("" for a flag).
  Args& option(const std::string& name, const std::string& value, const std::string& help,
               const std::string& default_value = "");
  Args& positional(const std::string& name, const std::string& help, bool required = true);
  // Returns false if --help was asked (help already printed).
  bool parse(int argc, char** argv);

  bool has(const std::string& name) const;
  std::string get(const std::string& name) const;  // last value or default
  std::vector<std::string> all(const std::string& name) const;
  std::string pos(std::size_t k) const;
  std::size_t npos() const { return positionals_.size(); }
  long long get_int(const std::string& name) const;
  double get_double(const std::string& name) const;
  std::string help() const;

 private:
  struct Opt {
    std::string name, value, help, def;
  };
  struct Pos {
    std::string name, help;
    bool required;
  };
  std::string command_, synopsis_, description_;
  std::vector<Opt> opts_;
  std::vector<Pos> pos_decl_;
  std::map<std::string, std::vector<std::string>> values_;
  std::vector<std::string> positionals_;
  const Opt* find(const std::string& name) const;
};

// Runs fn, turning the project's exceptions into messages on stderr and exit codes:
// UsageError and ConfigError -> 2, anything else -> 1.
int guarded(const char* command, const std::function<int()>& fn);

}  // namespace decm::app
