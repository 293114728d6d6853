#include "core/params.h"

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "core/error.h"

namespace ml {

void ParamSet::set(const std::string& name, const std::string& value, const std::string& origin) {
  values_[name] = Entry{value, origin};
}

void ParamSet::mark_read_from(const ParamSet& other) const {
  for (const std::string& name : other.used_)
    if (values_.count(name)) used_.insert(name);
}

std::string ParamSet::origin(const std::string& name) const {
  auto it = values_.find(name);
  return it == values_.end() ? std::string() : it->second.origin;
}

int parse_non_negative_int(const std::string& s) {
  size_t used = 0;
  int v = -1;
  try {
    v = std::stoi(s, &used);
  } catch (const std::exception&) {
    return -1;
  }
  return used == s.size() && v >= 0 ? v : -1;
}

int ParamSet::get_int(const std::string& name, int def) const {
  auto it = values_.find(name);
  if (it == values_.end()) return def;
  used_.insert(name);
  const std::string& v = it->second.value;
  int out = 0;
  auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
  if (ec != std::errc() || ptr != v.data() + v.size())
    fail("{}: parameter '{}' = '{}' is not an integer", it->second.origin, name, v);
  return out;
}

float ParamSet::get_float(const std::string& name, float def) const {
  auto it = values_.find(name);
  if (it == values_.end()) return def;
  used_.insert(name);
  const std::string& v = it->second.value;
  char* end = nullptr;
  float out = std::strtof(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size() || std::isnan(out))
    fail("{}: parameter '{}' = '{}' is not a number", it->second.origin, name, v);
  return out;
}

bool ParamSet::get_bool(const std::string& name, bool def) const {
  auto it = values_.find(name);
  if (it == values_.end()) return def;
  used_.insert(name);
  const std::string& v = it->second.value;
  if (v == "true" || v == "1" || v == "yes" || v == "on") return true;
  if (v == "false" || v == "0" || v == "no" || v == "off") return false;
  fail("{}: parameter '{}' = '{}' is not a boolean (true/false)", it->second.origin, name, v);
}

std::string ParamSet::get_string(const std::string& name, const std::string& def) const {
  auto it = values_.find(name);
  if (it == values_.end()) return def;
  used_.insert(name);
  return it->second.value;
}

std::vector<std::string> ParamSet::unused() const {
  std::vector<std::string> out;
  for (const auto& [name, e] : values_)
    if (!used_.count(name)) out.push_back(name);
  return out;
}

int get_count_param(const ParamSet& p, const std::string& name, int def, int min) {
  int v = p.get_int(name, def);
  if (v < min) fail("{}: parameter '{}' = {} must be at least {}", p.origin(name), name, v, min);
  return v;
}

}  // namespace ml
