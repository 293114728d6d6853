// Parameter access and value syntax of the Mitsuba XML loader (see mitsuba_xml_build.h).
// Value syntax follows mitsuba3 src/core/xml.cpp: numbers separated by commas and/or spaces,
// <rgb> with one or three values, <point>/<vector> with value="x, y, z" or x/y/z attributes,
// transform operations composed in document order, each new one multiplied on the left.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "io/mitsuba_xml_build.h"

namespace ml::mitsuba {

namespace fs = std::filesystem;

void fail_at(const XmlNode& at, const std::string& message) {
  throw LocatedError(fmt::format("{}: {}: {}", at.where(), at.describe(), message));
}

// ---------------------------------------------------------------------------------------------
// BuildContext

namespace {
void collect_ids(const XmlNode& n, std::map<std::string, const XmlNode*>& ids) {
  if (const std::string* id = n.attr("id"); id && n.tag != "ref" && n.tag != "alias") {
    auto [it, inserted] = ids.emplace(*id, &n);
    if (!inserted) fail_at(n, fmt::format("duplicate id '{}' (first used at {})", *id, it->second->where()));
  }
  for (const XmlNode& c : n.children) collect_ids(c, ids);
}

void collect_aliases(const XmlNode& n, std::map<std::string, const XmlNode*>& ids) {
  for (const XmlNode& c : n.children) {
    if (c.tag == "alias") {
      const std::string *from = c.attr("id"), *as = c.attr("as");
      if (!from || !as) fail_at(c, "<alias> needs id and as attributes");
      auto it = ids.find(*from);
      if (it == ids.end()) fail_at(c, fmt::format("alias of unknown id '{}'", *from));
      if (!ids.emplace(*as, it->second).second) fail_at(c, fmt::format("duplicate id '{}'", *as));
    }
    collect_aliases(c, ids);
  }
}
}  // namespace

BuildContext::BuildContext(Scene& s, const XmlDocument& d) : scene(s), doc(d) {
  collect_ids(doc.root, ids);
  collect_aliases(doc.root, ids);
}

const XmlNode& BuildContext::resolve(const XmlNode& ref) {
  const std::string* id = ref.attr("id");
  if (!id) fail_at(ref, "<ref> needs an id attribute");
  auto it = ids.find(*id);
  if (it == ids.end()) fail_at(ref, fmt::format("reference to unknown id '{}'", *id));
  referenced.insert(it->second);
  return *it->second;
}

std::string BuildContext::resolve_file(const XmlNode& at, const std::string& filename) {
  if (filename.empty()) fail_at(at, "empty filename");
  fs::path p(filename);
  std::vector<fs::path> candidates;
  if (p.is_absolute()) {
    candidates.push_back(p);
  } else {
    candidates.push_back(fs::path(at.file).parent_path() / p);
    candidates.push_back(fs::path(doc.root.file).parent_path() / p);
  }
  std::error_code ec;
  for (const fs::path& c : candidates)
    if (fs::is_regular_file(c, ec)) return c.lexically_normal().string();
  for (const fs::path& c : candidates)
    if (fs::exists(c, ec))  // there, but a folder, FIFO or device: say so rather than "not found"
      fail_at(at, fmt::format("file '{}' ({}) is not a regular file", filename, c.lexically_normal().string()));
  fail_at(at, fmt::format("file '{}' not found (looked for {})", filename, candidates.front().lexically_normal().string()));
}

std::shared_ptr<const Image> BuildContext::image(const XmlNode& at, const std::string& path, bool raw) {
  std::string key = (raw ? "raw:" : "srgb:") + path;
  auto it = images.find(key);
  if (it != images.end()) return it->second;
  std::shared_ptr<const Image> img;
  try {
    img = std::make_shared<const Image>(read_image(path, !raw));
  } catch (const Error& e) {
    fail_at(at, e.what());
  }
  if (img->width <= 0 || img->height <= 0) fail_at(at, fmt::format("image '{}' is empty", path));
  images.emplace(key, img);
  return img;
}

// ---------------------------------------------------------------------------------------------
// Value syntax

namespace {
bool is_sep(char c) { return c == ',' || std::isspace(static_cast<unsigned char>(c)); }

std::vector<std::string> tokenize(const std::string& s) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_sep(s[i])) ++i;
    size_t j = i;
    while (j < s.size() && !is_sep(s[j])) ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

std::string trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

const std::string& value_attr(const XmlNode& n) {
  const std::string* v = n.attr("value");
  if (!v) fail_at(n, "missing value attribute");
  return *v;
}

void check_attrs(const XmlNode& n, std::initializer_list<const char*> allowed) {
  for (const auto& attr : n.attrs) {
    const std::string& k = attr.first;  // (a named variable: clang 14 cannot capture bindings)
    if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return k == a; }))
      fail_at(n, fmt::format("unexpected attribute '{}'", k));
  }
}

Vec3 xyz_of(const XmlNode& n, float def) {
  if (const std::string* v = n.attr("value")) {
    if (n.has("x") || n.has("y") || n.has("z")) fail_at(n, "give either value or x/y/z, not both");
    std::vector<float> f = parse_floats(n, *v, "value");
    if (f.size() == 1) return Vec3(f[0]);
    if (f.size() != 3) fail_at(n, fmt::format("value \"{}\" must have 1 or 3 numbers, not {}", *v, f.size()));
    return Vec3(f[0], f[1], f[2]);
  }
  Vec3 r(def);
  const char* names[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i)
    if (const std::string* s = n.attr(names[i])) r[i] = parse_float(n, *s, names[i]);
  return r;
}

Vec3 named_vec3(const XmlNode& n, const char* attr) {
  const std::string* s = n.attr(attr);
  if (!s) fail_at(n, fmt::format("missing {} attribute", attr));
  std::vector<float> f = parse_floats(n, *s, attr);
  if (f.size() != 3) fail_at(n, fmt::format("{}=\"{}\" must have exactly 3 numbers", attr, *s));
  return Vec3(f[0], f[1], f[2]);
}

RGB parse_rgb_value(const XmlNode& n) {
  const std::string& v = value_attr(n);
  std::vector<float> f = parse_floats(n, v, "value");
  if (f.size() == 1) return RGB(f[0]);
  if (f.size() != 3) fail_at(n, fmt::format("an rgb value needs 1 or 3 numbers, \"{}\" has {}", v, f.size()));
  return RGB(f[0], f[1], f[2]);
}

}  // namespace

float parse_float(const XmlNode& at, const std::string& text, const std::string& what) {
  std::string t = trim(text);
  if (t.empty()) fail_at(at, fmt::format("{} is empty, expected a number", what));
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size()) fail_at(at, fmt::format("{}: \"{}\" is not a number", what, text));
  if (!std::isfinite(v) || std::abs(v) > 3.4e38)
    fail_at(at, fmt::format("{}: \"{}\" is not a finite number", what, text));
  return float(v);
}

std::vector<float> parse_floats(const XmlNode& at, const std::string& text, const std::string& what) {
  std::vector<float> out;
  for (const std::string& tok : tokenize(text)) out.push_back(parse_float(at, tok, what));
  return out;
}

Transform parse_transform(const XmlNode& tn) {
  Mat4 m;  // identity; each operation is applied after (multiplied on the left of) the previous ones
  for (const XmlNode& op : tn.children) {
    Mat4 t;
    try {
      if (op.tag == "translate") {
        check_attrs(op, {"x", "y", "z", "value"});
        t = Transform::translate(xyz_of(op, 0.f)).matrix();
      } else if (op.tag == "scale") {
        check_attrs(op, {"x", "y", "z", "value"});
        t = Transform::scale(xyz_of(op, 1.f)).matrix();
      } else if (op.tag == "rotate") {
        // Mitsuba: axis as x/y/z (or value="x, y, z"); "axis" is accepted as a synonym of value.
        check_attrs(op, {"x", "y", "z", "value", "axis", "angle"});
        const std::string* angle = op.attr("angle");
        if (!angle) fail_at(op, "missing angle attribute (degrees)");
        Vec3 axis;
        if (const std::string* a = op.attr("axis")) {
          std::vector<float> f = parse_floats(op, *a, "axis");
          if (f.size() != 3) fail_at(op, "axis must have 3 numbers");
          axis = Vec3(f[0], f[1], f[2]);
        } else {
          axis = xyz_of(op, 0.f);
        }
        if (length_squared(axis) == 0.f) fail_at(op, "rotation axis is zero");
        t = Transform::rotate(parse_float(op, *angle, "angle"), axis).matrix();
      } else if (op.tag == "matrix") {
        check_attrs(op, {"value"});
        std::vector<float> f = parse_floats(op, value_attr(op), "value");
        if (f.size() == 16) {
          for (int i = 0; i < 16; ++i) t.m[size_t(i)] = f[size_t(i)];
        } else if (f.size() == 9) {  // a 3x3 linear part, as Mitsuba 3 accepts
          for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) t(r, c) = f[size_t(r * 3 + c)];
        } else {
          fail_at(op, fmt::format("a matrix needs 16 numbers (row-major), or 9, not {}", f.size()));
        }
      } else if (op.tag == "lookat") {
        check_attrs(op, {"origin", "target", "up"});
        Vec3 origin = named_vec3(op, "origin"), target = named_vec3(op, "target");
        Vec3 up = op.has("up") ? named_vec3(op, "up") : Vec3(0.f);
        if (length_squared(target - origin) == 0.f) fail_at(op, "origin and target coincide");
        if (length_squared(up) == 0.f) up = Frame::from_normal(normalize(target - origin)).s;  // as Mitsuba does
        t = Transform::lookat(origin, target, up).matrix();
      } else {
        fail_at(op, "unknown transform operation (expected translate, rotate, scale, matrix or lookat)");
      }
    } catch (const LocatedError&) {
      throw;
    } catch (const Error& e) {
      fail_at(op, e.what());  // Transform's own checks (a degenerate lookat)
    }
    m = t * m;
  }
  check_attrs(tn, {"name"});
  try {
    return Transform(m);
  } catch (const Error&) {
    fail_at(tn, "the transform is singular (zero scale or degenerate matrix)");
  }
}

// ---------------------------------------------------------------------------------------------
// Props

namespace {
// Elements that hold one value; everything else is an object (or a reference to one).
bool is_value_tag(const std::string& t) {
  static const char* tags[] = {"float", "integer", "boolean", "string", "rgb",       "srgb",
                               "spectrum", "point", "vector", "transform", "blackbody", "color"};
  return std::any_of(std::begin(tags), std::end(tags), [&](const char* s) { return t == s; });
}
}  // namespace

Props::Props(BuildContext& ctx, const XmlNode& node) : ctx_(ctx), node_(node) {
  if (const std::string* t = node.attr("type")) type_ = *t;
  for (const auto& [k, v] : node.attrs)
    if (k != "type" && k != "id" && k != "name")
      ctx.warn(node, "unknown attribute {}=\"{}\" of {} ignored", k, v, node.describe());
  for (const XmlNode& c : node.children) {
    const std::string* name = c.attr("name");
    if (is_value_tag(c.tag) && !name) fail_at(c, "a parameter needs a name attribute");
    if (!name) {
      nested_.push_back(Entry{&c});
      continue;
    }
    auto [it, inserted] = params_.emplace(*name, Entry{&c});
    if (!inserted)
      fail_at(c, fmt::format("parameter '{}' given twice (first at line {})", *name, it->second.node->line));
  }
}

const XmlNode* Props::param(const std::string& name) {
  auto it = params_.find(name);
  if (it == params_.end()) return nullptr;
  it->second.used = true;
  return it->second.node;
}

void Props::ignore(const std::string& name) { param(name); }

void Props::ignore_all() {
  for (auto& [k, e] : params_) e.used = true;
  for (Entry& e : nested_) e.used = true;
}

void Props::fail_param(const std::string& name, const std::string& message) const {
  auto it = params_.find(name);
  fail_at(it != params_.end() ? *it->second.node : node_, message);
}

const XmlNode& Props::use(Entry& e) {
  e.used = true;
  return *e.node;
}

const XmlNode& Props::object_of(const XmlNode& n) { return n.tag == "ref" ? ctx_.resolve(n) : n; }

float Props::get_float(const std::string& name, float def) {
  auto it = params_.find(name);
  if (it == params_.end()) return def;
  const XmlNode& n = use(it->second);
  if (n.tag == "float" || n.tag == "integer") {
    check_attrs(n, {"name", "value"});
    return parse_float(n, value_attr(n), name);
  }
  if (n.tag == "spectrum") return get_rgb(name, RGB(def)).average();
  if (n.tag == "texture" || n.tag == "ref") {
    TextureRef t = texture_param(name, n);
    if (!t) return def;
    float mean = t->mean().average();
    ctx_.warn(n, "{}: a textured '{}' is not supported; using the texture's mean {}", node_.describe(), name, mean);
    return mean;
  }
  fail_at(n, fmt::format("'{}' must be a float", name));
}

int Props::get_int(const std::string& name, int def) {
  auto it = params_.find(name);
  if (it == params_.end()) return def;
  const XmlNode& n = use(it->second);
  if (n.tag != "integer" && n.tag != "float") fail_at(n, fmt::format("'{}' must be an integer", name));
  check_attrs(n, {"name", "value"});
  std::string t = trim(value_attr(n));
  char* end = nullptr;
  errno = 0;
  long long v = std::strtoll(t.c_str(), &end, 10);
  if (t.empty() || end != t.c_str() + t.size())
    fail_at(n, fmt::format("{}: \"{}\" is not an integer", name, value_attr(n)));
  if (errno == ERANGE || v < -2147483647LL || v > 2147483647LL)
    fail_at(n, fmt::format("{}: {} is out of range", name, t));
  return int(v);
}

bool Props::get_bool(const std::string& name, bool def) {
  auto it = params_.find(name);
  if (it == params_.end()) return def;
  const XmlNode& n = use(it->second);
  if (n.tag != "boolean") fail_at(n, fmt::format("'{}' must be a boolean", name));
  check_attrs(n, {"name", "value"});
  std::string v = trim(value_attr(n));
  for (char& c : v) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (v == "true") return true;
  if (v == "false") return false;
  fail_at(n, fmt::format("{}: \"{}\" is not a boolean (true or false)", name, value_attr(n)));
}

std::string Props::get_string(const std::string& name, const std::string& def) {
  auto it = params_.find(name);
  if (it == params_.end()) return def;
  const XmlNode& n = use(it->second);
  if (n.tag != "string") fail_at(n, fmt::format("'{}' must be a string", name));
  check_attrs(n, {"name", "value"});
  return value_attr(n);
}

RGB Props::get_rgb(const std::string& name, RGB def) {
  auto it = params_.find(name);
  if (it == params_.end()) return def;
  const XmlNode& n = use(it->second);
  if (n.tag == "float" || n.tag == "integer") return RGB(get_float(name, def.average()));
  if (n.tag == "rgb" || n.tag == "color") {
    check_attrs(n, {"name", "value"});
    return parse_rgb_value(n);
  }
  if (n.tag == "srgb") {  // Mitsuba 0.x: an sRGB-encoded colour
    check_attrs(n, {"name", "value"});
    RGB c = parse_rgb_value(n);
    return RGB(srgb_to_linear(c.r), srgb_to_linear(c.g), srgb_to_linear(c.b));
  }
  if (n.tag == "spectrum") {
    check_attrs(n, {"name", "value", "filename"});
    if (n.has("filename")) {
      ctx_.warn(n, "{}: spectrum files are not supported; '{}' keeps its default", node_.describe(), name);
      return def;
    }
    const std::string& v = value_attr(n);
    std::vector<std::string> toks = tokenize(v);
    if (toks.size() == 1 && toks[0].find(':') == std::string::npos) return RGB(parse_float(n, toks[0], name));
    if (toks.empty()) fail_at(n, "empty spectrum");
    double sum = 0;
    for (const std::string& tok : toks) {
      size_t colon = tok.find(':');
      if (colon == std::string::npos)
        fail_at(n, fmt::format("spectrum \"{}\": expected one value or wavelength:value pairs", v));
      parse_float(n, tok.substr(0, colon), "wavelength");
      sum += parse_float(n, tok.substr(colon + 1), name);
    }
    float mean = float(sum / double(toks.size()));
    ctx_.warn(n, "{}: spectral '{}' (wavelength:value pairs) is not supported; using the mean of the values, {}, as grey",
              node_.describe(), name, mean);
    return RGB(mean);
  }
  if (n.tag == "blackbody") {
    ctx_.warn(n, "{}: <blackbody> is not supported; '{}' keeps its default", node_.describe(), name);
    return def;
  }
  if (n.tag == "texture" || n.tag == "ref") {
    TextureRef t = texture_param(name, n);
    if (!t) return def;
    RGB mean = t->mean();
    ctx_.warn(n, "{}: a textured '{}' is not supported here; using the texture's mean ({}, {}, {})", node_.describe(),
              name, mean.r, mean.g, mean.b);
    return mean;
  }
  fail_at(n, fmt::format("'{}' must be a colour (rgb, spectrum or float)", name));
}

TextureRef Props::texture_param(const std::string& name, const XmlNode& n) {
  const XmlNode& obj = object_of(n);
  if (obj.tag != "texture")
    fail_at(n, fmt::format("'{}' refers to {}, which is not a texture", name, obj.describe()));
  return build_texture(ctx_, obj);
}

TextureRef Props::get_texture(const std::string& name, RGB def) {
  auto it = params_.find(name);
  if (it == params_.end()) return constant_texture(def);
  const XmlNode& n = *it->second.node;
  if (n.tag == "texture" || n.tag == "ref") {
    it->second.used = true;
    TextureRef t = texture_param(name, n);
    return t ? t : constant_texture(def);
  }
  const RGB v = get_rgb(name, def);
  // A negative reflectance is no material: the renderer takes it as given (energy is then
  // removed from every path through it), so say where it is.
  if (v.r < 0.f || v.g < 0.f || v.b < 0.f)
    ctx_.warn(n, "{}: '{}' = ({}, {}, {}) has a negative component", node_.describe(), name, v.r, v.g, v.b);
  return constant_texture(v);
}

std::optional<Vec3> Props::get_point(const std::string& name) {
  auto it = params_.find(name);
  if (it == params_.end()) return std::nullopt;
  const XmlNode& n = use(it->second);
  if (n.tag != "point" && n.tag != "vector") fail_at(n, fmt::format("'{}' must be a point or vector", name));
  check_attrs(n, {"name", "value", "x", "y", "z"});
  return xyz_of(n, 0.f);
}

Transform Props::get_transform(const std::string& name, const Transform& def) {
  auto it = params_.find(name);
  if (it == params_.end()) return def;
  const XmlNode& n = use(it->second);
  if (n.tag != "transform") fail_at(n, fmt::format("'{}' must be a <transform>", name));
  return parse_transform(n);
}

float Props::get_ior(const std::string& name, const char* default_name) {
  auto it = params_.find(name);
  float v;
  if (it == params_.end()) {
    v = *lookup_ior(default_name);
  } else if (it->second.node->tag == "string") {
    std::string s = get_string(name, default_name);
    std::optional<float> ior = lookup_ior(s);
    if (!ior)
      fail_param(name, fmt::format("unknown IOR name '{}' (known: vacuum, air, water, bk7, polypropylene, "
                                   "acrylic glass, diamond, ... or give a number)",
                                   s));
    v = *ior;
  } else {
    v = get_float(name, 1.f);
  }
  if (!(v > 0.f)) fail_param(name, fmt::format("'{}' = {} must be positive", name, v));
  return v;
}

std::vector<const XmlNode*> Props::nested(const std::string& tag) {
  std::vector<const XmlNode*> out;
  for (Entry& e : nested_) {
    const XmlNode& obj = object_of(*e.node);
    if (obj.tag == tag) {
      e.used = true;
      out.push_back(&obj);
    }
  }
  return out;
}

std::vector<std::pair<std::string, const XmlNode*>> Props::named_objects(const std::string& tag) {
  std::vector<std::pair<std::string, const XmlNode*>> out;
  for (auto& [name, e] : params_) {
    if (is_value_tag(e.node->tag)) continue;
    const XmlNode& obj = object_of(*e.node);
    if (obj.tag == tag) {
      e.used = true;
      out.emplace_back(name, &obj);
    }
  }
  return out;
}

void Props::report_unused() {
  for (auto& [name, e] : params_)
    if (!e.used)
      ctx_.warn(*e.node, "unused parameter '{}' ({}) of {}: not supported here, ignored", name, e.node->describe(),
                node_.describe());
  for (Entry& e : nested_)
    if (!e.used) ctx_.warn(*e.node, "{} nested in {} is not supported here, ignored", e.node->describe(), node_.describe());
  ignore_all();  // report once
}

// ---------------------------------------------------------------------------------------------
// Tables

std::optional<float> lookup_ior(const std::string& name_in) {
  // mitsuba3 include/mitsuba/render/ior.h (the same list as Mitsuba 0.6).
  static const std::pair<const char*, float> table[] = {
      {"vacuum", 1.0f},          {"helium", 1.000036f},      {"hydrogen", 1.000132f},
      {"air", 1.000277f},        {"carbon dioxide", 1.00045f}, {"water", 1.3330f},
      {"acetone", 1.36f},        {"ethanol", 1.361f},        {"carbon tetrachloride", 1.461f},
      {"glycerol", 1.4729f},     {"benzene", 1.501f},        {"silicone oil", 1.52045f},
      {"bromine", 1.661f},       {"water ice", 1.31f},       {"fused quartz", 1.458f},
      {"pyrex", 1.470f},         {"acrylic glass", 1.49f},   {"polypropylene", 1.49f},
      {"bk7", 1.5046f},          {"sodium chloride", 1.544f}, {"amber", 1.55f},
      {"pet", 1.5750f},          {"diamond", 2.419f}};
  std::string name = trim(name_in);
  for (char& c : name) c = char(std::tolower(static_cast<unsigned char>(c)));
  for (const auto& [n, v] : table)
    if (name == n) return v;
  return std::nullopt;
}

bool lookup_conductor(const std::string& name, RGB* eta, RGB* k) {
  // RGB reductions of the measured spectra Mitsuba ships (data/ior/*.eta.spd, *.k.spd), the
  // same values Tungsten and Nori use; "none" is Mitsuba's ideal mirror (eta 0, k 1).
  struct Metal {
    const char* name;
    RGB eta, k;
  };
  static const Metal table[] = {
      {"none", RGB(0.f), RGB(1.f)},
      {"Ag", RGB(0.1552646489f, 0.1167232965f, 0.1383806959f), RGB(4.8283433224f, 3.1222459278f, 2.1469504455f)},
      {"Al", RGB(1.6574599595f, 0.8803689579f, 0.5212287346f), RGB(9.2238691996f, 6.2695232477f, 4.8370012281f)},
      {"Au", RGB(0.1431189557f, 0.3749570432f, 1.4424785571f), RGB(3.9831604247f, 2.3857207478f, 1.6032152899f)},
      {"Be", RGB(4.1850592788f, 3.1850604423f, 2.7840913457f), RGB(3.8354398268f, 3.0101260162f, 2.8690088743f)},
      {"Cr", RGB(4.3696828663f, 2.9167024892f, 1.6547005413f), RGB(5.2064337956f, 4.2313645277f, 3.7549467933f)},
      {"Cu", RGB(0.2004376970f, 0.9240334304f, 1.1022119527f), RGB(3.9129485033f, 2.4528477015f, 2.1421879552f)},
      {"Hg", RGB(2.3989314904f, 1.4400254917f, 0.9095512090f), RGB(6.3276269444f, 4.3719414152f, 3.4217899270f)},
      {"Ir", RGB(3.0864098394f, 2.0821938440f, 1.6178866805f), RGB(5.5921510077f, 4.0671757150f, 3.2672611269f)},
      {"K", RGB(0.0640493070f, 0.0464100621f, 0.0381842017f), RGB(2.1042155920f, 1.3489364357f, 0.9132113889f)},
      {"Li", RGB(0.2657871942f, 0.1956102432f, 0.2209198538f), RGB(3.5401743407f, 2.3111306542f, 1.6685930000f)},
      {"Mo", RGB(4.4837010280f, 3.5254578255f, 2.7760769438f), RGB(4.1111307988f, 3.4208716252f, 3.1506031404f)},
      {"Na", RGB(0.0602665320f, 0.0561412435f, 0.0619909494f), RGB(3.1792906496f, 2.1124800781f, 1.5790940266f)},
      {"Nb", RGB(3.4201353595f, 2.7901921379f, 2.3955856658f), RGB(3.4413817900f, 2.7376437930f, 2.5799132708f)},
      {"Ni", RGB(2.3672753521f, 1.6633583302f, 1.4670554172f), RGB(4.4988329911f, 3.0501643957f, 2.3454274399f)},
      {"Rh", RGB(2.5857954933f, 1.8601866068f, 1.5544279524f), RGB(6.7822927110f, 4.7029501026f, 3.9760892461f)},
      {"Ta", RGB(2.0625846607f, 2.3930915569f, 2.6280684948f), RGB(2.4080467973f, 1.7413705864f, 1.9470377016f)},
      {"TiN", RGB(1.6484691607f, 1.1504482522f, 1.3797795097f), RGB(3.3684596226f, 1.9434888540f, 1.1020123347f)},
      {"V", RGB(4.2775126218f, 3.5131538236f, 2.7611257461f), RGB(3.4911844504f, 2.8893580874f, 3.1116965117f)},
      {"VN", RGB(2.8656011588f, 2.1191817791f, 1.9400767149f), RGB(3.0323264950f, 2.0561075580f, 1.6162930914f)},
      {"W", RGB(4.3707029924f, 3.3002972445f, 2.9982666528f), RGB(3.5006778591f, 2.6048652781f, 2.2731930614f)},
  };
  auto lower = [](std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  std::string want = lower(trim(name));
  for (const Metal& m : table)
    if (lower(m.name) == want) {
      *eta = m.eta;
      *k = m.k;
      return true;
    }
  return false;
}

}  // namespace ml::mitsuba
