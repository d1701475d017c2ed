#pragma once
// Reading a run's summary.json (written by app/runner.cpp) with nlohmann-json. Header-only
// so that every command that looks at run directories can use it. Any thread.
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace decm::app {

// The whole file as JSON; an empty object when there is no such file. Throws
// std::runtime_error naming the file when it is not JSON (cut short, damaged).
inline nlohmann::json read_summary(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nlohmann::json::object();
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": not valid JSON (" + e.what() + ")");
  }
}

// One value as text: a string as it is, a number as JSON writes it, "" for null, for a
// missing key, and for a file that is missing or damaged.
inline std::string summary_text(const nlohmann::json& j, const std::string& key) {
  if (!j.is_object() || !j.contains(key)) return "";
  const nlohmann::json& v = j[key];
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

}  // namespace decm::app
