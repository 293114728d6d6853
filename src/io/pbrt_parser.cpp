// pbrt scene parser (pbrt_parser.h).
#include "io/pbrt_parser.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>

#include "core/error.h"

namespace ml::pbrt {

namespace {

constexpr int kMaxIncludeDepth = 32;

// How a directive's positional arguments look (pbrt-v4 parser.cpp's dispatch).
struct Shape {
  int strings;      // leading quoted strings
  int numbers;      // then this many numbers (bare or in [ ]), -1: none
  bool params;      // then a parameter list
  bool word = false;  // one bare word (ActiveTransform)
};

const std::map<std::string, Shape>& directive_shapes() {
  static const std::map<std::string, Shape> t = {
      {"AttributeBegin", {0, -1, false}},  {"AttributeEnd", {0, -1, false}},   {"TransformBegin", {0, -1, false}},
      {"TransformEnd", {0, -1, false}},    {"ObjectEnd", {0, -1, false}},      {"WorldBegin", {0, -1, false}},
      {"WorldEnd", {0, -1, false}},        {"ReverseOrientation", {0, -1, false}}, {"Identity", {0, -1, false}},
      {"Translate", {0, 3, false}},        {"Scale", {0, 3, false}},           {"Rotate", {0, 4, false}},
      {"LookAt", {0, 9, false}},           {"Transform", {0, 16, false}},      {"ConcatTransform", {0, 16, false}},
      {"TransformTimes", {0, 2, false}},   {"ActiveTransform", {0, -1, false, true}},
      {"CoordinateSystem", {1, -1, false}}, {"CoordSysTransform", {1, -1, false}}, {"ObjectBegin", {1, -1, false}},
      {"ObjectInstance", {1, -1, false}},  {"NamedMaterial", {1, -1, false}},  {"ColorSpace", {1, -1, false}},
      {"Include", {1, -1, false}},         {"Import", {1, -1, false}},         {"MakeNamedMaterial", {1, -1, true}},
      {"MakeNamedMedium", {1, -1, true}},  {"Shape", {1, -1, true}},           {"Material", {1, -1, true}},
      {"LightSource", {1, -1, true}},      {"AreaLightSource", {1, -1, true}}, {"Camera", {1, -1, true}},
      {"Film", {1, -1, true}},             {"Sampler", {1, -1, true}},         {"PixelFilter", {1, -1, true}},
      {"Integrator", {1, -1, true}},       {"Accelerator", {1, -1, true}},     {"SurfaceIntegrator", {1, -1, true}},
      {"Texture", {3, -1, true}},          {"Attribute", {1, -1, true}},       {"Option", {0, -1, true}},
      {"MediumInterface", {1, -1, false}},
  };
  return t;
}

class TokenStream {
 public:
  explicit TokenStream(const std::string& main) : main_dir_(std::filesystem::path(main).parent_path()) { push(main, {}); }

  std::optional<Token> next() {
    if (peeked_) {
      std::optional<Token> t = std::move(peeked_);
      peeked_.reset();
      return t;
    }
    while (!files_.empty()) {
      if (std::optional<Token> t = files_.back()->next()) return t;
      files_.pop_back();
      canonical_.pop_back();
    }
    return std::nullopt;
  }
  const std::optional<Token>& peek() {
    if (!peeked_) peeked_ = next();
    return peeked_;
  }

  void push(const std::string& path, const Loc& at) {
    if (int(files_.size()) >= kMaxIncludeDepth)
      fail("{}: Include nested more than {} deep (a cycle?)", at.str(), kMaxIncludeDepth);
    std::string canonical = path;
    std::error_code ec;
    std::filesystem::path c = std::filesystem::weakly_canonical(path, ec);
    if (!ec) canonical = c.string();
    for (const std::string& f : canonical_)
      if (f == canonical) fail("{}: '{}' includes itself", at.str(), path);
    try {
      files_.push_back(std::make_unique<Tokenizer>(path));
    } catch (const Error& e) {
      if (at.file) fail("{}: {}", at.str(), e.what());
      throw;
    }
    canonical_.push_back(canonical);
  }

  // pbrt-v4 resolves relative names against the main file's folder; included files written
  // for their own folder are found there next.
  std::string resolve(const std::string& name, const Loc& at) const {
    std::filesystem::path p(name);
    if (p.is_absolute()) return name;
    std::filesystem::path a = main_dir_ / p;
    if (std::filesystem::exists(a)) return a.string();
    std::filesystem::path b = std::filesystem::path(*at.file).parent_path() / p;
    if (std::filesystem::exists(b)) return b.string();
    return a.string();
  }

 private:
  std::filesystem::path main_dir_;
  std::vector<std::unique_ptr<Tokenizer>> files_;
  std::vector<std::string> canonical_;  // of files_, for the cycle check
  std::optional<Token> peeked_;
};

bool parse_number(const std::string& s, double* out) {
  if (s.empty()) return false;
  char c = s[0];
  if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.')) return false;
  errno = 0;
  char* end = nullptr;
  double v = std::strtod(s.c_str(), &end);
  // Numbers are used as floats: one that overflows a float is as malformed as a word.
  if (end != s.c_str() + s.size() || !std::isfinite(v) || std::abs(v) > 3.4e38) return false;
  *out = v;
  return true;
}

double number_token(const Token& t, const std::string& directive) {
  double v;
  if (!parse_number(t.text, &v)) fail("{}: {}: expected a number, found '{}'", t.loc.str(), directive, t.text);
  return v;
}

Token expect_token(TokenStream& ts, const Loc& at, const std::string& what) {
  std::optional<Token> t = ts.next();
  if (!t) fail("{}: unexpected end of file: {}", at.str(), what);
  return *t;
}

// Numbers, bare or in [ ]; exactly `count` of them.
std::vector<double> read_numbers(TokenStream& ts, const Directive& d, int count) {
  std::vector<double> v;
  Token t = expect_token(ts, d.loc, fmt::format("{} needs {} numbers", d.name, count));
  bool bracket = t.text == "[";
  if (!bracket) v.push_back(number_token(t, d.name));
  while (int(v.size()) < count || bracket) {
    Token u = expect_token(ts, d.loc, fmt::format("{} needs {} numbers", d.name, count));
    if (bracket && u.text == "]") break;
    v.push_back(number_token(u, d.name));
  }
  if (int(v.size()) != count) fail("{}: {} needs {} numbers, found {}", d.loc.str(), d.name, count, v.size());
  return v;
}

Param read_param(TokenStream& ts, const Token& decl) {
  Param p;
  p.loc = decl.loc;
  std::string s = decl.unquoted();
  size_t a = s.find_first_not_of(" \t"), sp = s.find_first_of(" \t", a);
  size_t b = sp == std::string::npos ? sp : s.find_first_not_of(" \t", sp);
  if (a == std::string::npos || b == std::string::npos || s.find_first_of(" \t", b) != std::string::npos)
    fail("{}: parameter declaration \"{}\" must be \"type name\"", decl.loc.str(), s);
  p.type = s.substr(a, sp - a);
  p.name = s.substr(b);
  static const char* kTypes[] = {"integer", "float", "point2", "vector2", "point3", "vector3", "normal3", "normal",
                                 "point", "vector", "color", "rgb", "spectrum", "blackbody", "bool", "string",
                                 "texture"};
  bool known = false;
  for (const char* t : kTypes) known = known || p.type == t;
  if (!known) fail("{}: parameter \"{}\": unknown type '{}'", decl.loc.str(), s, p.type);
  auto value = [&](const Token& t) {
    if (t.is_string()) {
      p.strings.push_back(t.unquoted());
    } else if (t.text == "true" || t.text == "false") {
      p.strings.push_back(t.text);
    } else {
      double v;
      if (!parse_number(t.text, &v))
        fail("{}: parameter \"{}\": expected a value, found '{}'", t.loc.str(), s, t.text);
      p.numbers.push_back(v);
    }
  };
  Token t = expect_token(ts, decl.loc, fmt::format("parameter \"{}\" has no value", s));
  if (t.text == "[") {
    while (true) {
      Token u = expect_token(ts, decl.loc, fmt::format("parameter \"{}\": missing ]", s));
      if (u.text == "]") break;
      if (u.text == "[") fail("{}: parameter \"{}\": nested [", u.loc.str(), s);
      value(u);
    }
  } else if (t.text == "]") {
    fail("{}: parameter \"{}\": unexpected ]", t.loc.str(), s);
  } else {
    value(t);
  }
  if (!p.strings.empty() && !p.numbers.empty())
    fail("{}: parameter \"{}\": mixes strings and numbers", decl.loc.str(), s);
  return p;
}

}  // namespace

void parse_pbrt_file(const std::string& path, const std::function<void(Directive&)>& handle) {
  TokenStream ts(path);
  while (std::optional<Token> t = ts.next()) {
    Directive d;
    d.name = t->text;
    d.loc = t->loc;
    auto it = directive_shapes().find(d.name);
    if (it == directive_shapes().end()) {
      if (t->is_string() || t->text == "[" || t->text == "]")
        fail("{}: expected a directive, found {}", d.loc.str(), t->text);
      fail("{}: unknown directive '{}'", d.loc.str(), d.name);
    }
    const Shape& shape = it->second;
    for (int i = 0; i < shape.strings; ++i) {
      Token s = expect_token(ts, d.loc, fmt::format("{} needs a quoted name", d.name));
      if (!s.is_string()) fail("{}: {} needs a quoted string, found '{}'", s.loc.str(), d.name, s.text);
      d.strings.push_back(s.unquoted());
    }
    if (d.name == "MediumInterface" && ts.peek() && ts.peek()->is_string()) {  // an optional exterior
      d.strings.push_back(ts.next()->unquoted());
    }
    if (shape.numbers > 0) d.numbers = read_numbers(ts, d, shape.numbers);
    if (shape.word) {
      Token w = expect_token(ts, d.loc, "ActiveTransform needs StartTime, EndTime or All");
      d.word = w.text;
    }
    std::string context = d.strings.empty() ? d.name : fmt::format("{} \"{}\"", d.name, d.strings.back());
    if (d.name == "Texture" && d.strings.size() == 3) context = fmt::format("Texture \"{}\" \"{}\"", d.strings[0], d.strings[2]);
    std::vector<Param> params;
    if (shape.params)
      while (ts.peek() && ts.peek()->is_string()) params.push_back(read_param(ts, *ts.next()));
    d.params = ParamList(std::move(params), d.loc, context);
    if (d.name == "Include" || d.name == "Import") {
      ts.push(ts.resolve(d.strings[0], d.loc), d.loc);
      continue;
    }
    handle(d);
  }
}

}  // namespace ml::pbrt
