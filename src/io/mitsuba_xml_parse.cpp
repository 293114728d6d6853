// First stage of the Mitsuba XML loader: files -> XmlNode tree (see mitsuba_xml_parse.h).
#include "io/mitsuba_xml_parse.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include <fmt/format.h>
#include <pugixml.hpp>

#include "core/error.h"
#include "core/file_read.h"

namespace ml::mitsuba {

namespace fs = std::filesystem;

const std::string* XmlNode::attr(std::string_view name) const {
  for (const auto& [k, v] : attrs)
    if (k == name) return &v;
  return nullptr;
}

std::string XmlNode::where() const { return fmt::format("{}:{}", file, line); }

std::string XmlNode::describe() const {
  std::string s = "<" + tag;
  for (const char* key : {"type", "name", "id"})
    if (const std::string* v = attr(key)) s += fmt::format(" {}=\"{}\"", key, *v);
  return s + ">";
}

std::string camel_to_snake(std::string_view in) {
  auto lower = [](char c) { return std::islower(static_cast<unsigned char>(c)) != 0; };
  auto upper = [](char c) { return std::isupper(static_cast<unsigned char>(c)) != 0; };
  std::string out;
  out.reserve(in.size() + 4);
  for (size_t i = 0; i < in.size();) {
    if (i > 0 && lower(in[i - 1]) && upper(in[i])) {
      out += '_';
      while (i < in.size() && upper(in[i])) out += char(std::tolower(static_cast<unsigned char>(in[i++])));
    } else {
      out += in[i++];
    }
  }
  return out;
}

namespace {

// Maps pugixml's byte offsets to 1-based line numbers (pugixml reports offsets only).
class LineTable {
 public:
  explicit LineTable(const std::string& text) {
    starts_.push_back(0);
    for (size_t i = 0; i < text.size(); ++i)
      if (text[i] == '\n') starts_.push_back(i + 1);
  }
  int line(ptrdiff_t offset) const {
    if (offset < 0) return 0;
    return int(std::upper_bound(starts_.begin(), starts_.end(), size_t(offset)) - starts_.begin());
  }
  int column(ptrdiff_t offset) const {
    int l = line(offset);
    return l > 0 ? int(size_t(offset) - starts_[size_t(l - 1)]) + 1 : 0;
  }

 private:
  std::vector<size_t> starts_;
};

struct SourceFile {
  std::string path;
  std::string text;
  LineTable lines{text};
  SourceFile(std::string p, std::string t) : path(std::move(p)), text(std::move(t)) {}
};

// Nesting deeper than this is not a scene but a malicious or broken file; refusing it keeps the
// recursive conversion below from exhausting the stack.
constexpr int kMaxDepth = 200;
constexpr int kMaxIncludeDepth = 32;  // Mitsuba's MI_XML_INCLUDE_MAX_RECURSION is 15; be lenient

bool is_ident_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

class Parser {
 public:
  Parser(const std::map<std::string, std::string>& defines, Warnings& warnings) : warnings_(warnings) {
    for (const auto& [k, v] : defines) params_[k] = Param{v, true, false};
  }

  XmlDocument parse_top(const std::string& path) {
    std::string text = read_regular_file(path, kMaxSceneTextBytes, "scene file");
    XmlDocument doc;
    auto src = std::make_unique<SourceFile>(path, std::move(text));
    pugi::xml_document xml;
    load(*src, xml);
    pugi::xml_node root = xml.document_element();
    int line = src->lines.line(root.offset_debug());
    if (std::strcmp(root.name(), "scene") != 0)
      fail("{}:{}: the root element must be <scene>, found <{}>", path, line, root.name());
    stack_.push_back(canonical(path));
    doc.root.tag = "scene";
    doc.root.file = path;
    doc.root.line = line;
    doc.version = "3.0.0";
    if (pugi::xml_attribute v = root.attribute("version")) {
      std::string version = substitute(v.value(), *src, line, "version", "scene");
      doc.version = version;
      doc.version_major = parse_major(version, *src, line);
    } else {
      warnings_.add("{}:{}: <scene> has no version attribute; assuming the Mitsuba 3 dialect", path, line);
    }
    for (pugi::xml_attribute a : root.attributes())
      if (std::strcmp(a.name(), "version") != 0)
        warnings_.add("{}:{}: unknown attribute '{}' of <scene> ignored", path, line, a.name());
    convert_children(root, *src, doc.root, 1);
    for (const auto& [name, p] : params_)
      if (p.from_define && !p.used)
        warnings_.add("{}: the define {}={} is not used by the scene (no ${} in any attribute)", path, name, p.value, name);
    return doc;
  }

 private:
  struct Param {
    std::string value;
    bool from_define = false;
    bool used = false;
  };

  static std::string canonical(const std::string& path) {
    std::error_code ec;
    fs::path p = fs::weakly_canonical(fs::absolute(path), ec);
    return ec ? path : p.string();
  }

  void load(const SourceFile& src, pugi::xml_document& xml) {
    pugi::xml_parse_result r = xml.load_buffer(src.text.data(), src.text.size(), pugi::parse_default);
    if (!r)
      fail("{}:{}: malformed XML (column {}): {}", src.path, src.lines.line(r.offset), src.lines.column(r.offset),
           r.description());
    if (!xml.document_element()) fail("{}:1: malformed XML: no root element", src.path);
  }

  int parse_major(const std::string& version, const SourceFile& src, int line) {
    // Mitsuba requires "major.minor.patch"; accept "3" or "0.6" too, refuse anything non-numeric.
    size_t pos = 0;
    int major = 0;
    try {
      major = std::stoi(version, &pos);
    } catch (...) {
      pos = 0;
    }
    if (pos == 0 || major < 0)
      fail("{}:{}: could not parse the scene version \"{}\" (expected e.g. 3.0.0 or 0.6.0)", src.path, line, version);
    return major;
  }

  // Mitsuba's substitution: every "$name" is replaced by the longest parameter name that matches
  // there; a '$' that matches none is an error.
  std::string substitute(const std::string& value, const SourceFile& src, int line, const char* attr,
                         const char* tag) {
    if (value.find('$') == std::string::npos) return value;
    std::string out;
    for (size_t i = 0; i < value.size();) {
      if (value[i] != '$') {
        out += value[i++];
        continue;
      }
      Param* best = nullptr;
      size_t best_len = 0;
      for (auto& [name, p] : params_)
        if (name.size() > best_len && value.compare(i + 1, name.size(), name) == 0) {
          best = &p;
          best_len = name.size();
        }
      if (!best) {
        size_t j = i + 1;
        while (j < value.size() && is_ident_char(value[j])) ++j;
        std::string name = value.substr(i + 1, j - i - 1);
        if (name.empty())
          fail("{}:{}: stray '$' in attribute {}=\"{}\" of <{}>", src.path, line, attr, value, tag);
        fail("{}:{}: undefined parameter ${} in attribute {}=\"{}\" of <{}> (give it a <default name=\"{}\" .../> or "
             "-D {}=...)",
             src.path, line, name, attr, value, tag, name, name);
      }
      best->used = true;
      out += best->value;
      i += 1 + best_len;
    }
    return out;
  }

  void convert_children(const pugi::xml_node& parent, const SourceFile& src, XmlNode& out, int depth) {
    for (pugi::xml_node child : parent.children()) {
      switch (child.type()) {
        case pugi::node_element: convert_element(child, src, out, depth); break;
        case pugi::node_pcdata:
        case pugi::node_cdata:
          fail("{}:{}: unexpected text \"{}\" inside <{}> (Mitsuba scenes keep values in attributes)", src.path,
               src.lines.line(child.offset_debug()), std::string(child.value()).substr(0, 40), parent.name());
        default: break;  // comments, processing instructions, doctype
      }
    }
  }

  void convert_element(const pugi::xml_node& el, const SourceFile& src, XmlNode& parent, int depth) {
    int line = src.lines.line(el.offset_debug());
    if (depth > kMaxDepth) fail("{}:{}: elements nested deeper than {} levels", src.path, line, kMaxDepth);
    std::string tag = el.name();
    std::vector<std::pair<std::string, std::string>> attrs;
    for (pugi::xml_attribute a : el.attributes())
      attrs.emplace_back(a.name(), substitute(a.value(), src, line, a.name(), tag.c_str()));
    auto get = [&](const char* key) -> const std::string* {
      for (const auto& [k, v] : attrs)
        if (k == key) return &v;
      return nullptr;
    };

    if (tag == "default") {
      const std::string *name = get("name"), *value = get("value");
      if (!name || name->empty() || !value)
        fail("{}:{}: <default> needs non-empty name and value attributes", src.path, line);
      for (const auto& [k, v] : attrs)
        if (k != "name" && k != "value") fail("{}:{}: unexpected attribute '{}' in <default>", src.path, line, k);
      if (!params_.count(*name)) params_[*name] = Param{*value, false, false};
      return;
    }
    if (tag == "include") {
      const std::string* filename = get("filename");
      if (!filename || filename->empty())
        fail("{}:{}: <include> needs a filename attribute", src.path, line);
      include(*filename, src, line, parent, depth);
      return;
    }

    XmlNode node;
    node.tag = tag;
    // Mitsuba 0.x called it lookAt; Mitsuba 3 renames it the same way when upgrading.
    std::string lower = tag;
    for (char& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (lower == "lookat") node.tag = "lookat";
    node.file = src.path;
    node.line = line;
    for (auto& [k, v] : attrs)
      if (k == "name") v = camel_to_snake(v);
    node.attrs = std::move(attrs);
    convert_children(el, src, node, depth + 1);
    parent.children.push_back(std::move(node));
  }

  void include(const std::string& filename, const SourceFile& src, int line, XmlNode& parent, int depth) {
    fs::path p(filename);
    if (p.is_relative()) p = fs::path(src.path).parent_path() / p;
    std::string path = p.lexically_normal().string();
    std::string canon = canonical(path);
    if (std::find(stack_.begin(), stack_.end(), canon) != stack_.end()) {
      std::string chain;
      for (const auto& s : stack_) chain += fs::path(s).filename().string() + " -> ";
      fail("{}:{}: <include filename=\"{}\"> would include '{}' inside itself (cycle: {}{})", src.path, line, filename,
           path, chain, fs::path(canon).filename().string());
    }
    if (int(stack_.size()) >= kMaxIncludeDepth)
      fail("{}:{}: includes nested deeper than {} files", src.path, line, kMaxIncludeDepth);
    std::string text;
    try {
      text = read_regular_file(path, kMaxSceneTextBytes, "included file");
    } catch (const Error& e) {
      fail("{}:{}: {}", src.path, line, e.what());
    }
    auto inc = std::make_unique<SourceFile>(path, std::move(text));
    pugi::xml_document xml;
    load(*inc, xml);
    pugi::xml_node root = xml.document_element();
    stack_.push_back(canon);
    if (std::strcmp(root.name(), "scene") == 0) {
      // Its version only matters for names, and every dialect's names are normalised alike.
      for (pugi::xml_attribute a : root.attributes())
        if (std::strcmp(a.name(), "version") != 0)
          warnings_.add("{}:{}: unknown attribute '{}' of <scene> ignored", inc->path,
                        inc->lines.line(root.offset_debug()), a.name());
      convert_children(root, *inc, parent, depth);
    } else {
      convert_element(root, *inc, parent, depth);  // a file holding one object (Mitsuba allows it)
    }
    stack_.pop_back();
  }

  Warnings& warnings_;
  std::map<std::string, Param> params_;
  std::vector<std::string> stack_;  // canonical paths of the files being read, outermost first
};

}  // namespace

XmlDocument parse_mitsuba_xml(const std::string& path, const std::map<std::string, std::string>& defines,
                              Warnings& warnings) {
  Parser parser(defines, warnings);
  return parser.parse_top(path);
}

}  // namespace ml::mitsuba
