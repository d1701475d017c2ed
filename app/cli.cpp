#include "app/cli.h"

#include <cstdio>
#include <cstdlib>

#include "engine/preset.h"

namespace decm::app {

Args::Args(std::string command, std::string synopsis, std::string description)
    : command_(std::move(command)), synopsis_(std::move(synopsis)), description_(std::move(description)) {}

Args& Args::option(const std::string& name, const std::string& value, const std::string& help,
                   const std::string& default_value) {
  opts_.push_back({name, value, help, default_value});
  return *this;
}

Args& Args::positional(const std::string& name, const std::string& help, bool required) {
  pos_decl_.push_back({name, help, required});
  return *this;
}

const Args::Opt* Args::find(const std::string& name) const {
  for (const auto& o : opts_)
    if (o.name == name) return &o;
  return nullptr;
}

bool Args::parse(int argc, char** argv) {
  for (int k = 0; k < argc; ++k) {
    std::string a = argv[k];
    if (a == "--help" || a == "-h") {
      std::fputs(help().c_str(), stdout);
      return false;
    }
    if (a.rfind("--", 0) == 0 && a.size() > 2) {
      std::string name = a.substr(2), value;
      bool inline_value = false;
      if (const auto eq = name.find('='); eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        inline_value = true;
      }
      const Opt* o = find(name);
      if (!o)
        throw UsageError("decm " + command_ + ": unknown option --" + name + " (see decm " + command_ + " --help)");
      if (o->value.empty()) {
        if (inline_value) throw UsageError("decm " + command_ + ": --" + name + " takes no value");
        values_[name].push_back("1");
      } else {
        if (!inline_value) {
          if (k + 1 >= argc) throw UsageError("decm " + command_ + ": --" + name + " needs " + o->value);
          value = argv[++k];
        }
        values_[name].push_back(value);
      }
    } else {
      positionals_.push_back(a);
    }
  }
  std::size_t required = 0;
  for (const auto& p : pos_decl_) required += p.required ? 1 : 0;
  if (positionals_.size() < required)
    throw UsageError("decm " + command_ + ": missing " + pos_decl_[positionals_.size()].name + "\nusage: decm " +
                     command_ + " " + synopsis_);
  if (positionals_.size() > pos_decl_.size())
    throw UsageError("decm " + command_ + ": unexpected argument '" + positionals_[pos_decl_.size()] + "'");
  return true;
}

bool Args::has(const std::string& name) const { return values_.count(name) > 0; }

std::string Args::get(const std::string& name) const {
  const auto it = values_.find(name);
  if (it != values_.end() && !it->second.empty()) return it->second.back();
  const Opt* o = find(name);
  return o ? o->def : std::string();
}

std::vector<std::string> Args::all(const std::string& name) const {
  const auto it = values_.find(name);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

std::string Args::pos(std::size_t k) const { return k < positionals_.size() ? positionals_[k] : std::string(); }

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

std::string Args::help() const {
  std::string h = "usage: decm " + command_ + " " + synopsis_ + "\n\n" + description_ + "\n";
  if (!pos_decl_.empty()) {
    h += "\narguments:\n";
    for (const auto& p : pos_decl_) {
      char line[512];
      std::snprintf(line, sizeof line, "  %-22s %s\n", p.name.c_str(), p.help.c_str());
      h += line;
    }
  }
  h += "\noptions:\n";
  for (const auto& o : opts_) {
    std::string left = "--" + o.name + (o.value.empty() ? "" : " " + o.value);
    std::string right = o.help + (o.def.empty() ? "" : " (default " + o.def + ")");
    char line[1024];
    std::snprintf(line, sizeof line, "  %-22s %s\n", left.c_str(), right.c_str());
    h += line;
  }
  h += "  --help                 this text\n";
  return h;
}

int guarded(const char* command, const std::function<int()>& fn) {
  try {
    return fn();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s\n", e.what());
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
