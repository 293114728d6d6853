// Wavefront OBJ geometry: read_obj_mesh and the parsing shared with load_obj_scene.
// tinyobjloader does the tokenising; what it does not check (face indices in range, polygons
// over its 255-corner limit) is checked here, so that a bad file is an ml::Error naming the
// file and line rather than a crash or silently wrong mesh.
#include <algorithm>
#include <limits>
#include <cstdint>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include "core/file_read.h"
#include "io/loaders.h"
#include "io/obj_common.h"

namespace ml {
namespace obj {
namespace {

std::string read_text(const std::string& path) { return read_regular_file(path, kMaxSceneTextBytes, "OBJ"); }

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r' || s.front() == '.')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '\n')) s.remove_suffix(1);
  return s;
}

bool starts_with_word(std::string_view line, std::string_view word) {
  return line.size() > word.size() && line.substr(0, word.size()) == word &&
         (line[word.size()] == ' ' || line[word.size()] == '\t');
}

struct BadFace {
  size_t line = 0;  // 0: not found
  std::string what;
};

// The next token of a line (blank-separated), removed from `rest`; empty at its end.
std::string_view next_token(std::string_view& rest) {
  const size_t b = rest.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) {
    rest = {};
    return {};
  }
  rest.remove_prefix(b);
  const size_t e = rest.find_first_of(" \t\r");
  std::string_view tok = rest.substr(0, e);
  rest.remove_prefix(e == std::string_view::npos ? rest.size() : e);
  return tok;
}

// tinyobjloader reports out-of-range indices only as one warning pointing at the last line,
// so on that error path we rescan the text the way it resolves indices (positive: 1-based
// into the whole file; negative: relative to the count read so far) to name the line.
BadFace locate_bad_face(std::string_view text, long nv, long nvt, long nvn) {
  long seen[3] = {0, 0, 0};
  const long total[3] = {nv, nvt, nvn};
  const char* kind[3] = {"vertex (v)", "texture coordinate (vt)", "normal (vn)"};
  size_t pos = 0, line_no = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
    if (starts_with_word(line, "v")) ++seen[0];
    else if (starts_with_word(line, "vt")) ++seen[1];
    else if (starts_with_word(line, "vn")) ++seen[2];
    else if (starts_with_word(line, "f")) {
      std::string_view rest = line.substr(2);
      for (std::string_view tok = next_token(rest); !tok.empty(); tok = next_token(rest)) {
        for (int field = 0; field < 3 && !tok.empty(); ++field) {
          size_t slash = tok.find('/');
          std::string_view num = tok.substr(0, slash);
          tok.remove_prefix(slash == std::string_view::npos ? tok.size() : slash + 1);
          long idx = 0;
          if (num.empty() || std::from_chars(num.data(), num.data() + num.size(), idx).ec != std::errc()) continue;
          if (idx > total[field])
            return {line_no, fmt::format("face refers to {} {} but the file has only {}", kind[field], idx, total[field])};
          if (idx < 0 && seen[field] + idx < 0)
            return {line_no, fmt::format("relative {} index {} reaches before the first one ({} defined so far)",
                                         kind[field], idx, seen[field])};
        }
      }
    }
  }
  return {};
}

// tinyobjloader reads numbers with atof-like leniency: "nan" became 0, "3abc" and "3.9" the
// index 3, and an index too large for an int wrapped to a real vertex. This pass reads every
// statement strictly first: malformed numbers and indices are errors naming the line, a
// non-finite coordinate a warning (its triangles are dropped, as PLY's are), unknown
// statements one warning with their count.
struct StrictScan {
  std::vector<size_t> nonfinite_vertices;  // 0-based v indices with a NaN or infinite coordinate
};

StrictScan scan_strictly(const std::string& path, std::string_view text, Warnings& warnings) {
  static const char* const kKnown[] = {"v", "vt", "vn", "vp", "f", "l", "p", "o", "g", "s", "usemtl", "mtllib",
                                       "cstype", "deg", "bmat", "step", "curv", "curv2", "surf", "parm", "trim",
                                       "hole", "scrv", "sp", "end", "con", "mg", "lod", "usemap", "maplib",
                                       "shadow_obj", "trace_obj", "ctech", "stech", "bevel", "c_interp", "d_interp"};
  StrictScan out;
  size_t pos = 0, line_no = 0, nv = 0, unknown = 0, first_unknown = 0;
  std::string first_unknown_word;
  int nonfinite_warnings = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view rest = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    std::string_view word = next_token(rest);
    if (word.empty() || word.front() == '#') continue;
    // A line continued with '\\' is read whole by tinyobjloader; leave it alone here.
    if (!rest.empty() && rest.back() == '\\') continue;
    if (word == "v" || word == "vt" || word == "vn") {
      float values[7];
      int n = 0;
      bool finite = true;
      for (std::string_view tok = next_token(rest); !tok.empty(); tok = next_token(rest)) {
        if (tok.front() == '+') tok.remove_prefix(1);
        float f = 0.f;
        auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), f);
        if (ec != std::errc() || ptr != tok.data() + tok.size())
          fail("OBJ '{}': line {}: '{}' in a '{}' statement is not a number", path, line_no, tok, word);
        if (n < 7) values[n] = f;
        ++n;
        finite = finite && std::isfinite(f);
      }
      const int need = word == "vt" ? 1 : 3;
      if (n < need) fail("OBJ '{}': line {}: '{}' needs at least {} numbers, not {}", path, line_no, word, need, n);
      if (word == "v") {
        if (!finite) {
          out.nonfinite_vertices.push_back(nv);
          if (++nonfinite_warnings <= 3)
            warnings.add("OBJ '{}': line {}: vertex {} has a NaN or infinite coordinate; its triangles are dropped", path,
                         line_no, nv + 1);
        }
        ++nv;
      } else if (!finite) {
        fail("OBJ '{}': line {}: '{}' has a NaN or infinite value", path, line_no, word);
      }
      (void)values;
    } else if (word == "f" || word == "l" || word == "p") {
      for (std::string_view tok = next_token(rest); !tok.empty(); tok = next_token(rest)) {
        std::string_view corner = tok;
        for (int field = 0; field < 3 && !corner.empty(); ++field) {
          const size_t slash = corner.find('/');
          std::string_view num = corner.substr(0, slash);
          corner.remove_prefix(slash == std::string_view::npos ? corner.size() : slash + 1);
          if (num.empty() && field > 0) continue;  // "i//k"
          long long idx = 0;
          auto [ptr, ec] = std::from_chars(num.data(), num.data() + num.size(), idx);
          if (ec == std::errc::result_out_of_range || (ec == std::errc() && (idx > INT32_MAX || idx < -INT32_MAX)))
            fail("OBJ '{}': line {}: index '{}' is too large", path, line_no, num);
          if (ec != std::errc() || ptr != num.data() + num.size())
            fail("OBJ '{}': line {}: '{}' in a '{}' statement is not an index (corner '{}')", path, line_no, num, word,
                 tok);
          if (idx == 0) fail("OBJ '{}': line {}: index 0 in corner '{}' (OBJ indices start at 1)", path, line_no, tok);
        }
      }
    } else if (std::find(std::begin(kKnown), std::end(kKnown), word) == std::end(kKnown)) {
      if (unknown++ == 0) {
        first_unknown = line_no;
        first_unknown_word = std::string(word.substr(0, 40));
      }
    }
  }
  if (nonfinite_warnings > 3)
    warnings.add("OBJ '{}': {} vertices in all have NaN or infinite coordinates", path, nonfinite_warnings);
  if (unknown > 0)
    warnings.add("OBJ '{}': {} lines with statements that are not OBJ were skipped (the first at line {}: '{}')", path,
                 unknown, first_unknown, first_unknown_word);
  return out;
}

struct CornerKey {
  int v, vt, vn;
  bool operator==(const CornerKey&) const = default;
};
struct CornerKeyHash {
  size_t operator()(const CornerKey& k) const {
    uint64_t h = uint64_t(uint32_t(k.v)) * 0x9E3779B97F4A7C15ull;
    h ^= (uint64_t(uint32_t(k.vt)) + 0x7F4A7C159E3779B9ull + (h << 6) + (h >> 2));
    h ^= (uint64_t(uint32_t(k.vn)) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2));
    return size_t(h);
  }
};

}  // namespace

void parse(const std::string& path, bool with_materials, tinyobj::ObjReader& reader, Warnings& warnings) {
  std::string text = read_text(path);  // also gives a clear "cannot open" before tinyobjloader
  const StrictScan strict = scan_strictly(path, text, warnings);
  tinyobj::ObjReaderConfig cfg;
  cfg.triangulate = false;   // we fan-triangulate (tinyobjloader splits quads by the shorter diagonal)
  cfg.vertex_color = false;  // not used; saves memory
  bool ok;
  if (with_materials) {
    text.clear();
    text.shrink_to_fit();
    ok = reader.ParseFromFile(path, cfg);
  } else {
    // From a string, tinyobjloader reads mtllib from the (empty) text given here: no .mtl is
    // opened, and usemtl only produces "not found" warnings, dropped below.
    ok = reader.ParseFromString(text, "", cfg);
  }
  std::istringstream wl(reader.Warning());
  for (std::string line; std::getline(wl, line);) {
    std::string_view w = trim(line);
    if (w.empty()) continue;
    if (w.find("out of bounds") != std::string_view::npos) continue;  // checked below, with the line
    if (!with_materials && (w.find("aterial") != std::string_view::npos)) continue;
    warnings.add("OBJ '{}': {}", path, w);
  }
  std::string err(trim(reader.Error()));
  if (!ok) fail("OBJ '{}': {}", path, err.empty() ? "tinyobjloader could not parse the file" : err);
  if (!err.empty()) warnings.add("OBJ '{}': {}", path, err);

  // Coordinates tinyobjloader read as 0 that were NaN or infinite become NaN again, so that
  // Scene::build drops their triangles with its warning instead of keeping them at the origin.
  auto& attrib = const_cast<tinyobj::attrib_t&>(reader.GetAttrib());
  for (size_t v : strict.nonfinite_vertices)
    if (3 * v + 2 < attrib.vertices.size()) attrib.vertices[3 * v] = std::numeric_limits<float>::quiet_NaN();
  const tinyobj::attrib_t& a = reader.GetAttrib();
  const long nv = long(a.vertices.size() / 3), nvt = long(a.texcoords.size() / 2), nvn = long(a.normals.size() / 3);
  for (const tinyobj::shape_t& s : reader.GetShapes()) {
    size_t corners = 0;
    for (unsigned char n : s.mesh.num_face_vertices) corners += n;
    if (corners != s.mesh.indices.size())
      fail("OBJ '{}': object/group '{}' has a face with more than 255 corners (tinyobjloader's limit)", path, s.name);
    for (size_t i = 0; i < s.mesh.indices.size(); ++i) {
      const tinyobj::index_t& c = s.mesh.indices[i];
      if (c.vertex_index >= 0 && c.vertex_index < nv && c.texcoord_index >= -1 && c.texcoord_index < nvt &&
          c.normal_index >= -1 && c.normal_index < nvn)
        continue;
      if (text.empty()) text = read_text(path);
      BadFace bad = locate_bad_face(text, nv, nvt, nvn);
      if (bad.line) fail("OBJ '{}': line {}: {}", path, bad.line, bad.what);
      fail("OBJ '{}': object/group '{}' has a face index out of range (v {}, vt {}, vn {}; the file has {} v, {} vt, {} vn)",
           path, s.name, c.vertex_index + 1, c.texcoord_index + 1, c.normal_index + 1, nv, nvt, nvn);
    }
  }
}

TriangleMesh build_mesh(const tinyobj::ObjReader& reader, const std::string& name, int material, Warnings& warnings) {
  const tinyobj::attrib_t& a = reader.GetAttrib();
  const auto keep = [&](const tinyobj::mesh_t& m, size_t f) {
    return material == kAllMaterials || (f < m.material_ids.size() && m.material_ids[f] == material);
  };
  // First pass: count, and decide whether every corner has a normal / a uv.
  size_t triangles = 0, corners = 0, with_n = 0, with_uv = 0;
  for (const tinyobj::shape_t& s : reader.GetShapes()) {
    size_t off = 0;
    for (size_t f = 0; f < s.mesh.num_face_vertices.size(); ++f) {
      size_t n = s.mesh.num_face_vertices[f];
      if (keep(s.mesh, f) && n >= 3) {
        triangles += n - 2;
        for (size_t k = 0; k < n; ++k) {
          ++corners;
          with_n += s.mesh.indices[off + k].normal_index >= 0;
          with_uv += s.mesh.indices[off + k].texcoord_index >= 0;
        }
      }
      off += n;
    }
  }
  TriangleMesh mesh;
  mesh.name = name;
  if (triangles == 0) return mesh;
  // Normals: when only some corners have a vn (the derived OBJs write shapes marked
  // face_normals without them), the others get their polygon's normal, i.e. those faces are
  // flat-shaded, which is what a face without vn means; the rest keep smooth shading.
  const bool use_n = with_n > 0, fill_n = use_n && with_n < corners;
  const bool use_uv = with_uv == corners;
  if (fill_n)
    warnings.add("OBJ '{}': {} of {} face corners have no normal (vn); their faces are flat-shaded", name,
                 corners - with_n, corners);
  if (with_uv && !use_uv)
    warnings.add("OBJ '{}': only {} of {} face corners have a texture coordinate (vt); uvs dropped", name, with_uv,
                 corners);

  const auto position = [&](int v) {
    return Vec3(float(a.vertices[3 * size_t(v)]), float(a.vertices[3 * size_t(v) + 1]), float(a.vertices[3 * size_t(v) + 2]));
  };
  std::unordered_map<CornerKey, uint32_t, CornerKeyHash> unique;
  unique.reserve(std::min(corners, a.vertices.size()));
  mesh.indices.reserve(3 * triangles);
  Vec3 face_n;        // normal of the polygon being added (for corners without vn)
  int face_id = 0;    // running polygon number: corners without vn are unique per polygon
  const auto vertex = [&](const tinyobj::index_t& c) -> uint32_t {
    const bool own_n = use_n && c.normal_index >= 0;
    CornerKey key{c.vertex_index, use_uv ? c.texcoord_index : -1, !use_n ? -1 : own_n ? c.normal_index : -2 - face_id};
    auto [it, inserted] = unique.try_emplace(key, uint32_t(mesh.positions.size()));
    if (inserted) {
      if (mesh.positions.size() >= size_t(UINT32_MAX)) fail("OBJ '{}': more than 2^32 unique vertices", name);
      mesh.positions.push_back(position(c.vertex_index));
      if (own_n) {
        const size_t n = size_t(c.normal_index);
        mesh.normals.emplace_back(float(a.normals[3 * n]), float(a.normals[3 * n + 1]), float(a.normals[3 * n + 2]));
      } else if (use_n) {
        mesh.normals.push_back(face_n);
      }
      if (use_uv) {
        const size_t t = size_t(c.texcoord_index);
        mesh.uvs.emplace_back(float(a.texcoords[2 * t]), float(a.texcoords[2 * t + 1]));
      }
    }
    return it->second;
  };
  for (const tinyobj::shape_t& s : reader.GetShapes()) {
    size_t off = 0;
    for (size_t f = 0; f < s.mesh.num_face_vertices.size(); ++f) {
      size_t n = s.mesh.num_face_vertices[f];
      if (keep(s.mesh, f) && n >= 3) {
        if (fill_n) {
          // Newell's method: the polygon's area-weighted normal, along the winding's cross product.
          Vec3 sum;
          for (size_t k = 0; k < n; ++k) {
            const Vec3 p = position(s.mesh.indices[off + k].vertex_index);
            const Vec3 q = position(s.mesh.indices[off + (k + 1) % n].vertex_index);
            sum += Vec3((p.y - q.y) * (p.z + q.z), (p.z - q.z) * (p.x + q.x), (p.x - q.x) * (p.y + q.y));
          }
          const float len = length(sum);
          face_n = len > 0.f && std::isfinite(len) ? sum / len : Vec3(0.f);
          ++face_id;
        }
        const uint32_t v0 = vertex(s.mesh.indices[off]);
        uint32_t prev = vertex(s.mesh.indices[off + 1]);
        for (size_t k = 2; k < n; ++k) {
          const uint32_t cur = vertex(s.mesh.indices[off + k]);
          mesh.indices.insert(mesh.indices.end(), {v0, prev, cur});
          prev = cur;
        }
      }
      off += n;
    }
  }
  return mesh;
}

}  // namespace obj

TriangleMesh read_obj_mesh(const std::string& path, Warnings& warnings) {
  tinyobj::ObjReader reader;
  obj::parse(path, /*with_materials=*/false, reader, warnings);
  TriangleMesh mesh = obj::build_mesh(reader, path, obj::kAllMaterials, warnings);
  if (mesh.triangle_count() == 0) fail("OBJ '{}': no triangles (no face with 3 or more corners)", path);
  return mesh;
}

TriangleMesh read_obj_mesh(const std::string& path) {
  Warnings warnings;
  TriangleMesh mesh = read_obj_mesh(path, warnings);
  for (const std::string& w : warnings.list()) std::fprintf(stderr, "warning: %s\n", w.c_str());
  return mesh;
}

}  // namespace ml
