#pragma once
// The command line of every subcommand, on CLI11 (libcli11-dev): positional arguments,
// --flag, --key VALUE and --key=VALUE, repeatable options, a generated --help, and for
// an unknown option the nearest known one. Errors throw UsageError (exit code 2).
// Args declares a subcommand's options in one place and reads them back as text, so each
// command converts and checks its own values with messages that name the option.
#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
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
  Args(const Args&) = delete;
  Args& operator=(const Args&) = delete;
  // Declare options before parse(). `value` names the argument ("" for a flag).
  Args& option(const std::string& name, const std::string& value, const std::string& help,
               const std::string& default_value = "");
  // A name ending in "..." takes one or more arguments (run directories).
  Args& positional(const std::string& name, const std::string& help, bool required = true);
  // Returns false if --help was asked (help already printed).
  bool parse(int argc, char** argv);

  bool has(const std::string& name) const;         // given on the command line
  std::string get(const std::string& name) const;  // last value or default
  std::vector<std::string> all(const std::string& name) const;
  std::string pos(std::size_t k) const;  // the positionals in order, "" past the end
  std::size_t npos() const;
  long long get_int(const std::string& name) const;
  double get_double(const std::string& name) const;
  std::string help() const;

 private:
  struct Opt {
    std::string name, def;
    bool flag = false;
    CLI::Option* cli = nullptr;
    std::vector<std::string> values;
  };
  struct Pos {
    std::string name;
    bool many = false;                // NAME...: every value left
    std::string one;                  // a single positional: CLI11 fills it with one word
    std::vector<std::string> values;  // NAME...
  };
  std::string command_, synopsis_;
  CLI::App app_;
  // stable addresses: CLI11 writes into the vectors it was given
  std::vector<std::unique_ptr<Opt>> opts_;
  std::vector<std::unique_ptr<Pos>> pos_;
  const Opt* find(const std::string& name) const;
  [[noreturn]] void usage_error(const std::string& what) const;
  [[noreturn]] void unknown_option(const std::string& name) const;
};

// Runs fn, turning the project's exceptions into messages on stderr and exit codes:
// UsageError and ConfigError -> 2, anything else -> 1.
int guarded(const char* command, const std::function<int()>& fn);

}  // namespace decm::app
