#include "app/cli.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "engine/preset.h"
#include "engine/suggest.h"

namespace decm::app {

Args::Args(std::string command, std::string synopsis, std::string description)
    : command_(std::move(command)), synopsis_(std::move(synopsis)), app_(std::move(description), "decm " + command_) {
  // unknown options and surplus arguments are kept, to be reported with a suggestion
  app_.allow_extras();
  app_.get_formatter()->column_width(30);
  app_.footer("usage: decm " + command_ + " " + synopsis_ + "\n");
}

Args& Args::option(const std::string& name, const std::string& value, const std::string& help,
                   const std::string& default_value) {
  auto o = std::make_unique<Opt>();
  o->name = name;
  o->def = default_value;
  o->flag = value.empty();
  if (o->flag) {
    o->cli = app_.add_flag("--" + name)->description(help);
  } else {
    // one value per occurrence; an option given again adds a value (--set) or, for the
    // others, replaces it (the last one counts, as get() reads it)
    o->cli = app_.add_option("--" + name, o->values,
                             help + (default_value.empty() ? "" : " (default " + default_value + ")"))
                 ->expected(1)
                 ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
                 ->allow_extra_args(false)
                 ->type_name(value);
  }
  opts_.push_back(std::move(o));
  return *this;
}

Args& Args::positional(const std::string& name, const std::string& help, bool required) {
  auto p = std::make_unique<Pos>();
  const bool many = name.size() > 3 && name.ends_with("...");
  p->name = many ? name.substr(0, name.size() - 3) : name;
  p->many = many;
  // a single positional bound to a string, not a vector: CLI11 (2.1) hands a vector
  // every word left, so a second positional never got its word
  CLI::Option* o = many ? app_.add_option(p->name, p->values, help)->expected(-1)
                        : app_.add_option(p->name, p->one, help);
  o->type_name("");
  if (required) o->required();
  pos_.push_back(std::move(p));
  return *this;
}

const Args::Opt* Args::find(const std::string& name) const {
  for (const auto& o : opts_)
    if (o->name == name) return o.get();
  return nullptr;
}

void Args::usage_error(const std::string& what) const {
  throw UsageError("decm " + command_ + ": " + what + "\nusage: decm " + command_ + " " + synopsis_ + "   (decm " +
                   command_ + " --help for every option)");
}

void Args::unknown_option(const std::string& name) const {
  std::vector<std::string> known = {"--help"};
  for (const auto& o : opts_) known.push_back("--" + o->name);
  usage_error("unknown option " + name + did_you_mean(name, known));
}

bool Args::parse(int argc, char** argv) {
  std::vector<std::string> args(argv, argv + argc);
  // An unknown option first, with the nearest known one: CLI11 would take the word after
  // it for a positional and complain about that instead.
  for (std::size_t k = 0; k < args.size(); ++k) {
    const std::string& a = args[k];
    if (a == "--") break;
    if (a.size() < 3 || a.rfind("--", 0) != 0) continue;
    const std::string name = a.substr(2, a.find('=') == std::string::npos ? std::string::npos : a.find('=') - 2);
    if (name == "help") continue;
    if (const Opt* o = find(name)) {
      if (!o->flag && a.find('=') == std::string::npos) ++k;  // its value
      continue;
    }
    unknown_option("--" + name);
  }
  std::reverse(args.begin(), args.end());  // CLI11 takes them last first
  try {
    app_.parse(args);
  } catch (const CLI::CallForHelp&) {
    std::fputs(help().c_str(), stdout);
    return false;
  } catch (const CLI::ParseError& e) {
    usage_error(e.what());
  }
  for (const std::string& extra : app_.remaining()) {
    if (extra.size() > 1 && extra[0] == '-') unknown_option(extra.substr(0, extra.find('=')));
    usage_error("unexpected argument '" + extra + "'");
  }
  return true;
}

bool Args::has(const std::string& name) const {
  const Opt* o = find(name);
  return o && o->cli->count() > 0;
}

std::string Args::get(const std::string& name) const {
  const Opt* o = find(name);
  if (!o) return {};
  if (o->flag) return o->cli->count() > 0 ? "1" : o->def;
  return o->values.empty() ? o->def : o->values.back();
}

std::vector<std::string> Args::all(const std::string& name) const {
  const Opt* o = find(name);
  if (!o) return {};
  if (o->flag) return std::vector<std::string>(o->cli->count(), "1");
  return o->values;
}

std::string Args::pos(std::size_t k) const {
  for (const auto& p : pos_) {
    const std::size_t n = p->many ? p->values.size() : (app_.count(p->name) > 0 ? 1 : 0);
    if (k < n) return p->many ? p->values[k] : p->one;
    k -= n;
  }
  return {};
}

std::size_t Args::npos() const {
  std::size_t n = 0;
  for (const auto& p : pos_) n += p->many ? p->values.size() : (app_.count(p->name) > 0 ? 1 : 0);
  return n;
}

long long Args::get_int(const std::string& name) const {
  const std::string v = get(name);
  char* end = nullptr;
  const long long r = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0')
    throw UsageError("decm " + command_ + ": --" + name + " needs a whole number, got '" + v + "'");
  return r;
}

double Args::get_double(const std::string& name) const {
  const std::string v = get(name);
  char* end = nullptr;
  const double r = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0')
    throw UsageError("decm " + command_ + ": --" + name + " needs a number, got '" + v + "'");
  return r;
}

std::string Args::help() const { return app_.help(); }

int guarded(const char* command, const std::function<int()>& fn) {
  try {
    return fn();
  } catch (const UsageError& e) {
    // messages from shared helpers (--stages, --at ...) get the command's name
    const std::string m = e.what();
    std::fprintf(stderr, "%s%s\n", m.rfind("decm ", 0) == 0 ? "" : ("decm " + std::string(command) + ": ").c_str(),
                 m.c_str());
    return 2;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "decm %s: %s\n", command, e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "decm %s: %s\n", command, e.what());
    return 1;
  }
}

}  // namespace decm::app
