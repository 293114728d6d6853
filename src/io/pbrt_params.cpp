// pbrt parameter lists (pbrt_params.h).
#include "io/pbrt_params.h"

#include <cmath>

#include "io/mitsuba_xml_build.h"  // lookup_conductor: the RGB reductions of measured metals

namespace ml::pbrt {

namespace {

// CIE 1931 colour matching functions, the multi-lobe Gaussian fit of Wyman, Sloan and Shirley
// (JCGT 2013): accurate to about 1%, enough to reduce a spectrum to sRGB.
double lobe(double l, double mu, double s1, double s2) {
  double t = (l - mu) / (l < mu ? s1 : s2);
  return std::exp(-0.5 * t * t);
}
void cie_xyz(double l, double* x, double* y, double* z) {
  *x = 1.056 * lobe(l, 599.8, 37.9, 31.0) + 0.362 * lobe(l, 442.0, 16.0, 26.7) - 0.065 * lobe(l, 501.1, 20.4, 26.2);
  *y = 0.821 * lobe(l, 568.8, 46.9, 40.5) + 0.286 * lobe(l, 530.9, 16.3, 31.1);
  *z = 1.217 * lobe(l, 437.0, 11.8, 36.0) + 0.681 * lobe(l, 459.0, 26.0, 13.8);
}

// A spectrum (a function of nm) -> linear sRGB, normalised so that the constant 1 gives Y = 1.
template <class F>
RGB spectrum_to_rgb(F&& s) {
  double X = 0, Y = 0, Z = 0, Yw = 0;
  for (double l = 360; l <= 830; l += 1) {
    double x, y, z;
    cie_xyz(l, &x, &y, &z);
    double v = s(l);
    X += x * v;
    Y += y * v;
    Z += z * v;
    Yw += y;
  }
  X /= Yw;
  Y /= Yw;
  Z /= Yw;
  return RGB(float(3.2404542 * X - 1.5371385 * Y - 0.4985314 * Z), float(-0.9692660 * X + 1.8760108 * Y + 0.0415560 * Z),
             float(0.0556434 * X - 0.2040259 * Y + 1.0572252 * Z));
}

// Planck's law: the radiance of a black body at `kelvin`, up to a constant factor.
double planck(double nm, double kelvin) {
  const double c = 299792458., h = 6.62606957e-34, kb = 1.3806488e-23;
  double l = nm * 1e-9;
  return (2 * h * c * c) / (std::pow(l, 5) * (std::exp((h * c) / (l * kb * kelvin)) - 1));
}

const char* type_list(std::initializer_list<const char*> types) {
  static thread_local std::string s;
  s.clear();
  for (const char* t : types) s += (s.empty() ? "" : " or ") + std::string(t);
  return s.c_str();
}

}  // namespace

const Param* ParamList::find(const std::string& name) const {
  for (const Param& p : params_)
    if (p.name == name) return &p;
  return nullptr;
}

Param* ParamList::find_mutable(const std::string& name) {
  for (Param& p : params_)
    if (p.name == name) return &p;
  return nullptr;
}

const Param* ParamList::use(const std::string& name) {
  Param* p = find_mutable(name);
  if (p) p->used = true;
  return p;
}

void ParamList::fail_param(const Param& p, const std::string& message) const {
  ml::fail("{}: {}: parameter \"{} {}\": {}", p.loc.str(), context_, p.type, p.name, message);
}

void ParamList::fail(const std::string& message) const { ml::fail("{}: {}: {}", loc_.str(), context_, message); }

const Param& ParamList::expect(const Param& p, std::initializer_list<const char*> types, size_t group) const {
  bool ok = false;
  for (const char* t : types) ok = ok || p.type == t;
  if (!ok) fail_param(p, fmt::format("expected a {} parameter", type_list(types)));
  bool strings = p.type == "string" || p.type == "texture" || p.type == "bool";
  size_t n = strings ? p.strings.size() : p.numbers.size();
  if (strings ? !p.numbers.empty() : !p.strings.empty())
    fail_param(p, strings ? "expected quoted strings, not numbers" : "expected numbers, not strings");
  if (n == 0) fail_param(p, "no value given");
  if (n % group != 0) fail_param(p, fmt::format("{} values is not a multiple of {}", n, group));
  return p;
}

float ParamList::get_float(const std::string& name, float def) {
  const Param* p = use(name);
  if (!p) return def;
  expect(*p, {"float", "integer"}, 1);
  if (p->numbers.size() != 1) fail_param(*p, "expected one value");
  double v = p->numbers[0];
  if (!std::isfinite(float(v))) fail_param(*p, "the value is not a finite float");
  return float(v);
}

int ParamList::get_int(const std::string& name, int def) {
  const Param* p = use(name);
  if (!p) return def;
  expect(*p, {"integer"}, 1);
  if (p->numbers.size() != 1) fail_param(*p, "expected one value");
  double v = p->numbers[0];
  if (v != std::floor(v) || std::abs(v) > 2e9) fail_param(*p, fmt::format("{} is not an integer", v));
  return int(v);
}

bool ParamList::get_bool(const std::string& name, bool def) {
  const Param* p = use(name);
  if (!p) return def;
  expect(*p, {"bool"}, 1);
  if (p->strings.size() != 1) fail_param(*p, "expected one value");
  if (p->strings[0] == "true") return true;
  if (p->strings[0] == "false") return false;
  fail_param(*p, fmt::format("'{}' is neither true nor false", p->strings[0]));
}

std::string ParamList::get_string(const std::string& name, const std::string& def) {
  const Param* p = use(name);
  if (!p) return def;
  expect(*p, {"string"}, 1);
  if (p->strings.size() != 1) fail_param(*p, "expected one value");
  return p->strings[0];
}

std::vector<float> ParamList::get_floats(const std::string& name) {
  const Param* p = use(name);
  if (!p) return {};
  expect(*p, {"float"}, 1);
  std::vector<float> out;
  for (double v : p->numbers) {
    if (!std::isfinite(float(v))) fail_param(*p, "a value is not a finite float");
    out.push_back(float(v));
  }
  return out;
}

std::vector<int> ParamList::get_ints(const std::string& name) {
  const Param* p = use(name);
  if (!p) return {};
  expect(*p, {"integer"}, 1);
  std::vector<int> out;
  for (double v : p->numbers) {
    if (v != std::floor(v) || std::abs(v) > 2e9) fail_param(*p, fmt::format("{} is not an integer", v));
    out.push_back(int(v));
  }
  return out;
}

std::vector<Vec3> ParamList::get_vec3s(const std::string& name) {
  const Param* p = use(name);
  if (!p) return {};
  expect(*p, {"point3", "vector3", "normal3", "normal", "point", "vector"}, 3);
  std::vector<Vec3> out;
  for (size_t i = 0; i + 2 < p->numbers.size(); i += 3)
    out.push_back(Vec3(float(p->numbers[i]), float(p->numbers[i + 1]), float(p->numbers[i + 2])));
  return out;
}

std::vector<Vec2> ParamList::get_vec2s(const std::string& name) {
  const Param* p = use(name);
  if (!p) return {};
  expect(*p, {"point2", "vector2", "float"}, 2);  // pbrt-v3 wrote uv as "float uv"
  std::vector<Vec2> out;
  for (size_t i = 0; i + 1 < p->numbers.size(); i += 2) out.push_back(Vec2(float(p->numbers[i]), float(p->numbers[i + 1])));
  return out;
}

std::optional<RGB> ParamList::get_rgb(const std::string& name, Warnings& warnings) {
  const Param* p = use(name);
  if (!p) return std::nullopt;
  if (p->type == "rgb" || p->type == "color") {
    expect(*p, {"rgb", "color"}, 3);
    if (p->numbers.size() != 3) fail_param(*p, "expected three values");
    return RGB(float(p->numbers[0]), float(p->numbers[1]), float(p->numbers[2]));
  }
  if (p->type == "blackbody") {
    expect(*p, {"blackbody"}, 1);
    if (p->numbers.size() != 1) fail_param(*p, "expected one temperature (pbrt-v4)");
    double kelvin = p->numbers[0];
    if (!(kelvin > 0 && kelvin < 1e6)) fail_param(*p, fmt::format("temperature {} K must be in (0, 1e6)", kelvin));
    RGB c = spectrum_to_rgb([&](double l) { return planck(l, kelvin); });
    return c / c.luminance();  // pbrt-v4: emission scaled to luminance 1 (times "scale")
  }
  if (p->type == "spectrum") {
    if (!p->strings.empty()) {
      if (p->strings.size() != 1 || !p->numbers.empty()) fail_param(*p, "expected one spectrum name");
      const std::string& s = p->strings[0];
      RGB v;
      if (named_metal_spectrum(s, &v)) return v;
      if (named_glass_ior(s)) return RGB(*named_glass_ior(s));
      if (s.rfind("stdillum-", 0) == 0 || s.rfind("illum-", 0) == 0) {
        warnings.add("{}: {}: the illuminant spectrum '{}' is taken as white (luminance 1)", p->loc.str(), context_, s);
        return RGB(1.f);
      }
      fail_param(*p, fmt::format("unknown named spectrum '{}'", s));
    }
    expect(*p, {"spectrum"}, 1);
    if (p->numbers.size() == 1) return RGB(float(p->numbers[0]));
    if (p->numbers.size() % 2 != 0) fail_param(*p, "expected wavelength-value pairs");
    std::vector<std::pair<double, double>> pts;
    for (size_t i = 0; i + 1 < p->numbers.size(); i += 2) {
      if (!pts.empty() && !(p->numbers[i] > pts.back().first))
        fail_param(*p, "wavelengths must increase");
      pts.emplace_back(p->numbers[i], p->numbers[i + 1]);
    }
    auto eval = [&](double l) {  // piecewise linear, constant beyond the ends
      if (l <= pts.front().first) return pts.front().second;
      if (l >= pts.back().first) return pts.back().second;
      size_t i = 1;
      while (pts[i].first < l) ++i;
      double t = (l - pts[i - 1].first) / (pts[i].first - pts[i - 1].first);
      return pts[i - 1].second * (1 - t) + pts[i].second * t;
    };
    warnings.add("{}: {}: the sampled spectrum '{}' is reduced to RGB", p->loc.str(), context_, name);
    return spectrum_to_rgb(eval);
  }
  fail_param(*p, "expected an rgb, blackbody or spectrum value");
}

std::optional<std::string> ParamList::get_texture_name(const std::string& name) {
  const Param* p = find(name);
  if (!p || p->type != "texture") return std::nullopt;
  use(name);
  expect(*p, {"texture"}, 1);
  if (p->strings.size() != 1) fail_param(*p, "expected one texture name");
  return p->strings[0];
}

void ParamList::ignore_all() {
  for (Param& p : params_) p.used = true;
}

void ParamList::report_unused(Warnings& warnings) const {
  for (const Param& p : params_)
    if (!p.used) warnings.add("{}: {}: parameter \"{} {}\" is not supported; ignored", p.loc.str(), context_, p.type, p.name);
}

bool named_metal_spectrum(const std::string& name, RGB* value) {
  // "metal-<element>-eta" / "metal-<element>-k" (pbrt-v4 src/pbrt/util/spectrum.cpp).
  if (name.rfind("metal-", 0) != 0) return false;
  size_t dash = name.rfind('-');
  if (dash <= 6) return false;
  std::string metal = name.substr(6, dash - 6), part = name.substr(dash + 1);
  if (part != "eta" && part != "k") return false;
  RGB eta, k;
  if (!mitsuba::lookup_conductor(metal, &eta, &k)) return false;
  *value = part == "eta" ? eta : k;
  return true;
}

std::optional<float> named_glass_ior(const std::string& name) {
  // Sellmeier glasses of pbrt-v4 at the d line (587.6 nm), from the Schott catalogue.
  static const std::pair<const char*, float> table[] = {
      {"glass-BK7", 1.5168f},  {"glass-BAF10", 1.6700f}, {"glass-FK51A", 1.4866f}, {"glass-LASF9", 1.8503f},
      {"glass-F5", 1.6034f},   {"glass-F10", 1.7283f},   {"glass-F11", 1.7847f},   {"glass-SF5", 1.6727f},
      {"glass-SF10", 1.7283f}, {"glass-SF11", 1.7847f}};
  for (const auto& [n, v] : table)
    if (name == n) return v;
  return std::nullopt;
}

}  // namespace ml::pbrt
