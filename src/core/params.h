// Named parameters for integrators and methods, from the scene file and the command line.
// Every read marks the name as used, so that a misspelt or unsupported parameter is reported
// instead of silently ignored (pbrt's ReportUnused()).
#pragma once
#include <map>
#include <set>
#include <string>
#include <vector>

namespace ml {

// The whole of `s` as an integer >= 0 (std::stoi's syntax), or -1 when it is not one.
int parse_non_negative_int(const std::string& s);

class ParamSet {
 public:
  // `origin` names where a value came from ("command line", "scene.xml integrator").
  void set(const std::string& name, const std::string& value, const std::string& origin);
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  int get_int(const std::string& name, int def) const;
  float get_float(const std::string& name, float def) const;
  bool get_bool(const std::string& name, bool def) const;
  std::string get_string(const std::string& name, const std::string& def) const;
  // Names that were set but never read, each with its origin.
  std::vector<std::string> unused() const;
  std::string origin(const std::string& name) const;
  // Marks as used every name of this set that `other` (a copy of it with defaults added) read.
  void mark_read_from(const ParamSet& other) const;

 private:
  struct Entry {
    std::string value, origin;
  };
  std::map<std::string, Entry> values_;
  mutable std::set<std::string> used_;
};

// p.get_int(name, def), refused with an error naming its origin when below `min`.
int get_count_param(const ParamSet& p, const std::string& name, int def, int min);

}  // namespace ml
