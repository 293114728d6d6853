// Internal to src/io: a pbrt directive's parameter list ("type name" [ values ]) with typed
// getters. As pbrt-v4's ParameterDictionary, each getter marks what it read, and
// report_unused() names, with file and line, every parameter no builder asked for; a value of
// the wrong type or count is an error at the parameter's line.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "core/color.h"
#include "core/error.h"
#include "core/vec.h"
#include "io/pbrt_tokenizer.h"

namespace ml::pbrt {

struct Param {
  std::string type, name;
  std::vector<double> numbers;
  std::vector<std::string> strings;  // for string, texture, bool and named spectra
  Loc loc;
  bool used = false;
};

class ParamList {
 public:
  ParamList() = default;
  ParamList(std::vector<Param> params, Loc loc, std::string context)
      : params_(std::move(params)), loc_(std::move(loc)), context_(std::move(context)) {}

  const Loc& loc() const { return loc_; }
  const std::string& context() const { return context_; }  // e.g. `Shape "sphere"`
  bool has(const std::string& name) const { return find(name) != nullptr; }
  const Param* find(const std::string& name) const;
  // The parameter (marked used), or nullptr.
  const Param* use(const std::string& name);

  float get_float(const std::string& name, float def);
  int get_int(const std::string& name, int def);
  bool get_bool(const std::string& name, bool def);
  std::string get_string(const std::string& name, const std::string& def);
  std::vector<float> get_floats(const std::string& name);
  std::vector<int> get_ints(const std::string& name);
  // point3/vector3/normal (pbrt-v3's point/vector/normal too): groups of three.
  std::vector<Vec3> get_vec3s(const std::string& name);
  std::vector<Vec2> get_vec2s(const std::string& name);  // point2/vector2 (v3: float uv, st)
  // A colour: rgb/color, blackbody (the colour of a black body of that temperature, luminance
  // 1, pbrt-v4's normalisation), spectrum (named, or wavelength-value pairs reduced to RGB with
  // a warning). Absent: nothing. `warnings` receives what was approximated.
  std::optional<RGB> get_rgb(const std::string& name, Warnings& warnings);
  // The name of a "texture" parameter, or nothing when it is given otherwise or absent.
  std::optional<std::string> get_texture_name(const std::string& name);

  // Every parameter: used (no warning).
  void ignore_all();
  void ignore(const std::string& name) { use(name); }
  [[noreturn]] void fail_param(const Param& p, const std::string& message) const;
  [[noreturn]] void fail(const std::string& message) const;  // at the directive
  void report_unused(Warnings& warnings) const;

 private:
  Param* find_mutable(const std::string& name);
  const Param& expect(const Param& p, std::initializer_list<const char*> types, size_t group) const;

  std::vector<Param> params_;
  Loc loc_;
  std::string context_;
};

// Conductor optical constants of pbrt-v4's named spectra ("metal-Cu-eta", "metal-Au-k"), reduced
// to RGB; false for names it does not know.
bool named_metal_spectrum(const std::string& name, RGB* value);
// pbrt-v4's named glass spectra ("glass-BK7", ...), as one index of refraction (at 550 nm).
std::optional<float> named_glass_ior(const std::string& name);

}  // namespace ml::pbrt
