// OBJ and PLY readers (read_obj_mesh, read_ply_mesh) and the bare-OBJ scene loader
// (load_obj_scene): triangle counts of every shared OBJ against shared/scenes/README.md,
// PLY formats and scalar types giving identical meshes, and every malformed-input error.
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "io/loaders.h"
#include "scene/light.h"

namespace fs = std::filesystem;
using namespace ml;

namespace {

const std::string kScenes = std::string(MANYLIGHT_SHARED_DIR) + "/scenes/";

// A fresh folder per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           fmt::format("ml_objply_{}_{}_{}", ::getpid(), info->test_suite_name(), info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~TempDir() { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name), std::ios::binary) << text;
    return path(name);
  }

 private:
  fs::path dir_;
};

// Runs f, expects an ml::Error whose message contains every needle.
template <typename F>
void expect_error(F&& f, const std::vector<std::string>& needles) {
  try {
    f();
    ADD_FAILURE() << "no ml::Error thrown (expected one mentioning '" << needles.front() << "')";
  } catch (const Error& e) {
    for (const std::string& n : needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------- PLY writer for the tests

enum class PlyFormat { Ascii, LE, BE };
struct PlyProp {
  std::string type, name;
  std::string count_type;  // non-empty: a list
};
struct PlyElement {
  std::string name;
  std::vector<PlyProp> props;
  std::vector<std::vector<double>> rows;  // a list property takes [n, item0, ..., item(n-1)]
};

void put_binary(std::string& out, const std::string& type, double v, bool big) {
  unsigned char b[8];
  size_t n = 0;
  const auto put = [&](auto x) {
    n = sizeof(x);
    std::memcpy(b, &x, n);
  };
  if (type == "char" || type == "int8") put(int8_t(v));
  else if (type == "uchar" || type == "uint8") put(uint8_t(v));
  else if (type == "short" || type == "int16") put(int16_t(v));
  else if (type == "ushort" || type == "uint16") put(uint16_t(v));
  else if (type == "int" || type == "int32") put(int32_t(v));
  else if (type == "uint" || type == "uint32") put(uint32_t(v));
  else if (type == "float" || type == "float32") put(float(v));
  else if (type == "double" || type == "float64") put(double(v));
  else ADD_FAILURE() << "bad type " << type;
  if (big != (std::endian::native == std::endian::big)) std::reverse(b, b + n);
  out.append(reinterpret_cast<const char*>(b), n);
}

std::string ply_text(PlyFormat f, const std::vector<PlyElement>& elements) {
  std::string s = "ply\nformat ";
  s += f == PlyFormat::Ascii ? "ascii" : f == PlyFormat::LE ? "binary_little_endian" : "binary_big_endian";
  s += " 1.0\ncomment written by test_obj_ply\n";
  for (const PlyElement& e : elements) {
    s += fmt::format("element {} {}\n", e.name, e.rows.size());
    for (const PlyProp& p : e.props)
      s += p.count_type.empty() ? fmt::format("property {} {}\n", p.type, p.name)
                                : fmt::format("property list {} {} {}\n", p.count_type, p.type, p.name);
  }
  s += "end_header\n";
  for (const PlyElement& e : elements)
    for (const std::vector<double>& row : e.rows) {
      size_t k = 0;
      for (const PlyProp& p : e.props) {
        const size_t n = p.count_type.empty() ? 1 : size_t(row.at(k)) + 1;
        for (size_t i = 0; i < n; ++i, ++k) {
          const std::string& type = (!p.count_type.empty() && i == 0) ? p.count_type : p.type;
          if (f == PlyFormat::Ascii) s += fmt::format("{} ", row.at(k));
          else put_binary(s, type, row.at(k), f == PlyFormat::BE);
        }
      }
      if (f == PlyFormat::Ascii) s += "\n";
    }
  return s;
}

// Five vertices in a mix of scalar types, with properties and an element the reader must skip;
// a quad, a triangle, and a degenerate two-index face.
std::vector<PlyElement> test_mesh_elements() {
  PlyElement v{"vertex",
               {{"double", "x"}, {"float32", "y"}, {"int16", "z"}, {"uchar", "red"}, {"int", "junk", "uint8"},
                {"float", "nx"}, {"float", "ny"}, {"float", "nz"}, {"float", "s"}, {"double", "t"}},
               {}};
  v.rows = {{0.0, 0.0, -3, 255, 2, 7, 8, 0, 0, 1, 0.0, 0.0},
            {1.5, 0.0, -3, 0, 0, 0, 0, 1, 1.0, 0.0},
            {1.5, 2.25, -3, 12, 1, 99, 0, 0, 1, 1.0, 1.0},
            {0.0, 2.25, -3, 0, 0, 0, 0, 1, 0.0, 1.0},
            {3.0, 1.0, 4, 0, 3, 1, 2, 3, 0.6, 0.8, 0, 0.5, 0.25}};
  PlyElement m{"material", {{"float", "shininess"}, {"uint8", "tags", "int"}}, {{10.0, 2, 1, 2}, {20.0, 0}}};
  PlyElement f{"face",
               {{"uchar", "flags"}, {"uint", "vertex_indices", "uchar"}, {"float", "texcoord", "int16"}},
               {{1, 4, 0, 1, 2, 3, 2, 0.5, 0.5}, {0, 3, 1, 4, 2, 0}, {0, 2, 0, 1, 0}}};
  return {v, m, f};
}

TriangleMesh read_ply_quiet(const std::string& path) {
  Warnings w;
  return read_ply_mesh(path, w);
}

}  // namespace

// ------------------------------------------------------------------------------ PLY

TEST(PlyMesh, VeachAjarMesh000) {
  TriangleMesh m = read_ply_quiet(kScenes + "veach-ajar/models/Mesh000.ply");
  EXPECT_EQ(m.positions.size(), 23938u);
  EXPECT_EQ(m.triangle_count(), 47872u);
  EXPECT_EQ(m.normals.size(), m.positions.size());
  EXPECT_EQ(m.uvs.size(), m.positions.size());
  EXPECT_NO_THROW(m.validate());
  for (const Vec3& n : m.normals) ASSERT_NEAR(length(n), 1.f, 1e-2f);
}

TEST(PlyMesh, VeachAjarAllMeshesMatchReadme) {
  size_t tris = 0, verts = 0, files = 0;
  for (const auto& e : fs::directory_iterator(kScenes + "veach-ajar/models")) {
    if (e.path().extension() != ".ply") continue;
    Warnings w;
    TriangleMesh m = read_ply_mesh(e.path().string(), w);
    EXPECT_TRUE(w.list().empty()) << e.path() << ": " << w.list().front();
    EXPECT_NO_THROW(m.validate());
    tris += m.triangle_count();
    verts += m.positions.size();
    ++files;
  }
  EXPECT_EQ(files, 17u);
  EXPECT_EQ(tris, 130592u);  // README: 130 592 unique triangles, 67 024 vertices
  EXPECT_EQ(verts, 67024u);
}

TEST(PlyMesh, AsciiAndBothBinariesGiveTheSameMesh) {
  TempDir dir;
  const auto elements = test_mesh_elements();
  std::vector<TriangleMesh> meshes;
  for (PlyFormat f : {PlyFormat::Ascii, PlyFormat::LE, PlyFormat::BE}) {
    const std::string p = dir.write(fmt::format("mesh{}.ply", int(f)), ply_text(f, elements));
    Warnings w;
    meshes.push_back(read_ply_mesh(p, w));
    EXPECT_TRUE(w.contains("red") && w.contains("junk")) << "skipped vertex properties are reported";
    EXPECT_TRUE(w.contains("material")) << "skipped element is reported";
    EXPECT_TRUE(w.contains("flags") && w.contains("texcoord"));
    EXPECT_TRUE(w.contains("fewer than 3"));
  }
  const TriangleMesh& a = meshes[0];
  ASSERT_EQ(a.positions.size(), 5u);
  EXPECT_EQ(a.positions[2], Vec3(1.5f, 2.25f, -3.f));
  EXPECT_EQ(a.positions[4], Vec3(3.f, 1.f, 4.f));
  ASSERT_EQ(a.normals.size(), 5u);
  EXPECT_EQ(a.normals[4], Vec3(0.6f, 0.8f, 0.f));
  ASSERT_EQ(a.uvs.size(), 5u);
  EXPECT_EQ(a.uvs[4].x, 0.5f);
  EXPECT_EQ(a.uvs[4].y, 0.25f);
  // The quad is fanned from its first corner; the 2-index face is dropped.
  const std::vector<uint32_t> expected = {0, 1, 2, 0, 2, 3, 1, 4, 2};
  EXPECT_EQ(a.indices, expected);
  for (size_t i = 1; i < meshes.size(); ++i) {
    EXPECT_EQ(meshes[i].indices, a.indices);
    ASSERT_EQ(meshes[i].positions.size(), a.positions.size());
    for (size_t k = 0; k < a.positions.size(); ++k) {
      EXPECT_EQ(meshes[i].positions[k], a.positions[k]);
      EXPECT_EQ(meshes[i].normals[k], a.normals[k]);
      EXPECT_EQ(meshes[i].uvs[k].x, a.uvs[k].x);
      EXPECT_EQ(meshes[i].uvs[k].y, a.uvs[k].y);
    }
  }
}

TEST(PlyMesh, PolygonsAreFanTriangulatedAndUvNamesRecognised) {
  TempDir dir;
  for (const auto& [un, vn] : std::vector<std::pair<std::string, std::string>>{
           {"u", "v"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}}) {
    PlyElement v{"vertex", {{"float", "x"}, {"float", "y"}, {"float", "z"}, {"float", un}, {"float", vn}}, {}};
    for (int i = 0; i < 6; ++i) {
      const float a = float(i) * 2.f * kPi / 6.f;
      v.rows.push_back({std::cos(a), std::sin(a), 0.0, 0.1 * i, 0.2 * i});
    }
    PlyElement f{"face", {{"int", "vertex_index", "int"}}, {{6, 0, 1, 2, 3, 4, 5}}};
    const std::string p = dir.write("hex_" + un + ".ply", ply_text(PlyFormat::LE, {v, f}));
    TriangleMesh m = read_ply_quiet(p);
    const std::vector<uint32_t> fan = {0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 5};
    EXPECT_EQ(m.indices, fan) << un;
    ASSERT_EQ(m.uvs.size(), 6u) << un;
    EXPECT_FLOAT_EQ(m.uvs[5].y, 1.0f);
    EXPECT_TRUE(m.normals.empty());
  }
}

TEST(PlyMesh, HugeCountsAreRejectedBeforeAllocating) {
  TempDir dir;
  for (const char* format : {"binary_little_endian", "ascii"}) {
    const std::string head = fmt::format(
        "ply\nformat {} 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n", format);
    const std::string p = dir.write(fmt::format("huge_{}.ply", format), head + std::string(64, '0'));
    expect_error([&] { read_ply_quiet(p); }, {p, "line 3", "1000000000000"});
  }
  // Not absurd, but more than the body holds: 100 vertices (1200 bytes) in 48 bytes.
  const std::string p = dir.write(
      "short.ply", "ply\nformat binary_big_endian 1.0\nelement vertex 100\nproperty float x\nproperty float y\n"
                   "property float z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n" +
                       std::string(48, '\0'));
  expect_error([&] { read_ply_quiet(p); }, {p, "line 3", "vertex"});
  // More vertices than 32-bit indices can address.
  const std::string q = dir.write(
      "wide.ply", "ply\nformat ascii 1.0\nelement vertex 5000000000\nproperty float x\nproperty float y\n"
                  "property float z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n");
  expect_error([&] { read_ply_quiet(q); }, {q, "32-bit"});
}

TEST(PlyMesh, TruncatedBodies) {
  TempDir dir;
  for (PlyFormat f : {PlyFormat::Ascii, PlyFormat::LE, PlyFormat::BE}) {
    std::string text = ply_text(f, test_mesh_elements());
    // Cut inside the last face: the header's size check passes, the reads must not.
    text.resize(text.size() - (f == PlyFormat::Ascii ? 6 : 5));
    const std::string p = dir.write(fmt::format("trunc{}.ply", int(f)), text);
    expect_error([&] { read_ply_quiet(p); }, {p, "face 2", "truncated"});
  }
  // A list length that runs past the end of the file.
  PlyElement v{"vertex", {{"float", "x"}, {"float", "y"}, {"float", "z"}}, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}};
  PlyElement fc{"face", {{"int", "vertex_indices", "int"}}, {{3, 0, 1, 2}}};
  std::string text = ply_text(PlyFormat::LE, {v, fc});
  const size_t at = text.size() - 16;  // the face's count
  const int32_t big = 1 << 30;
  std::memcpy(&text[at], &big, 4);
  const std::string p = dir.write("longlist.ply", text);
  expect_error([&] { read_ply_quiet(p); }, {p, "face 0", "truncated"});
}

TEST(PlyMesh, BadIndicesAndTokens) {
  TempDir dir;
  PlyElement v{"vertex", {{"float", "x"}, {"float", "y"}, {"float", "z"}}, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}};
  for (PlyFormat f : {PlyFormat::Ascii, PlyFormat::LE}) {
    PlyElement fc{"face", {{"int", "vertex_indices", "uchar"}}, {{3, 0, 1, 2}, {3, 1, 7, 2}}};
    const std::string p = dir.write(fmt::format("range{}.ply", int(f)), ply_text(f, {v, fc}));
    expect_error([&] { read_ply_quiet(p); }, {p, "face 1", "index 7", "out of range"});
    fc.rows[1] = {3, 1, -2, 2};
    const std::string q = dir.write(fmt::format("neg{}.ply", int(f)), ply_text(f, {v, fc}));
    expect_error([&] { read_ply_quiet(q); }, {q, "face 1", "-2"});
  }
  std::string text = ply_text(PlyFormat::Ascii, {v, PlyElement{"face", {{"int", "vertex_indices", "uchar"}}, {{3, 0, 1, 2}}}});
  const size_t at = text.find("end_header\n") + 11;
  text.replace(text.find("1 ", at), 1, "abc");  // vertex 1's x
  const std::string p = dir.write("token.ply", text);
  expect_error([&] { read_ply_quiet(p); }, {p, "line 12", "vertex 1", "'abc'"});
}

TEST(PlyMesh, BadHeaders) {
  TempDir dir;
  const std::string good_tail = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                                "element face 1\nproperty list uchar int vertex_indices\n";
  const std::string body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  struct Case {
    std::string name, text;
    std::vector<std::string> needles;
  };
  const std::vector<Case> cases = {
      {"noend.ply", "ply\nformat ascii 1.0\n" + good_tail, {"end_header"}},
      {"format.ply", "ply\nformat binary_middle_endian 1.0\n" + good_tail + "end_header\n" + body,
       {"line 2", "unknown format", "binary_middle_endian"}},
      {"magic.ply", "plx\nformat ascii 1.0\n" + good_tail + "end_header\n" + body, {"line 1", "not a PLY"}},
      {"type.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty quad y\n", {"line 5", "quad"}},
      {"count.ply", "ply\nformat ascii 1.0\nelement vertex many\n", {"line 3", "many"}},
      {"nox.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float y\nproperty float z\nelement face 1\n"
       "property list uchar int vertex_indices\nend_header\n0 0\n1 0\n0 1\n3 0 1 2\n",
       {"line 3", "'x'"}},
      {"noface.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                     "end_header\n0 0 0\n1 0 0\n0 1 0\n", {"face"}},
      {"floatidx.ply", "ply\nformat ascii 1.0\n" + good_tail.substr(0, good_tail.find("property list")) +
                           "property list uchar float vertex_indices\nend_header\n" + body, {"line 8", "integer"}},
      {"keyword.ply", "ply\nformat ascii 1.0\nelemnt vertex 3\n", {"line 3", "elemnt"}},
      {"empty.ply", "", {"end_header"}},
  };
  for (const Case& c : cases) {
    const std::string p = dir.write(c.name, c.text);
    std::vector<std::string> needles = c.needles;
    needles.push_back(p);
    expect_error([&] { read_ply_quiet(p); }, needles);
  }
  expect_error([&] { read_ply_quiet(dir.path("absent.ply")); }, {"absent.ply"});
  // The good header itself parses (so the cases above fail for the reason they name).
  EXPECT_EQ(read_ply_quiet(dir.write("ok.ply", "ply\nformat ascii 1.0\n" + good_tail + "end_header\n" + body))
                .triangle_count(), 1u);
}

// ------------------------------------------------------------------------------ OBJ mesh

TEST(ObjMesh, EverySharedObjMatchesReadmeCounts) {
  // shared/scenes/README.md, "Scenes" and "Counts" tables. water.obj (a helper mesh of
  // CornellBox-Water) is in neither: 4 900 triangles, counted from its 'f' lines.
  const std::map<std::string, size_t> expected = {
      {"cornell-box-mcguire/CornellBox-Original.obj", 36}, {"cornell-box-mcguire/CornellBox-Mirror.obj", 36},
      {"cornell-box-mcguire/CornellBox-Glossy.obj", 1112}, {"cornell-box-mcguire/CornellBox-Sphere.obj", 2188},
      {"cornell-box-mcguire/CornellBox-Water.obj", 7088},  {"cornell-box-mcguire/CornellBox-Empty-RG.obj", 12},
      {"cornell-box-mcguire/CornellBox-Empty-CO.obj", 12}, {"cornell-box-mcguire/CornellBox-Empty-White.obj", 12},
      {"cornell-box-mcguire/CornellBox-Empty-Squashed.obj", 12}, {"cornell-box-mcguire/water.obj", 4900},
      {"cornell-box-bitterli/cornell-box.derived.obj", 36}, {"veach-mis/veach-mis.derived.obj", 6676},
      {"modern-hall/modern-hall.derived.obj", 31247},       {"sponza-dabrovic/sponza.obj", 66447},
      // cornell-fog: 36 + 12 triangles (the README's row), one mesh per wall, box and light.
      {"cornell-fog/meshes/backwall.obj", 2}, {"cornell-fog/meshes/ceiling.obj", 2}, {"cornell-fog/meshes/floor.obj", 2},
      {"cornell-fog/meshes/leftwall.obj", 2}, {"cornell-fog/meshes/rightwall.obj", 2}, {"cornell-fog/meshes/light.obj", 2},
      {"cornell-fog/meshes/shortbox.obj", 12}, {"cornell-fog/meshes/tallbox.obj", 12}, {"cornell-fog/meshes/fogbox.obj", 12},
  };
  size_t modern_hall_models = 0, model_files = 0, found = 0;
  for (const auto& e : fs::recursive_directory_iterator(kScenes)) {
    if (e.path().extension() != ".obj") continue;
    const std::string rel = fs::relative(e.path(), kScenes).string();
    Warnings w;
    TriangleMesh m = read_obj_mesh(e.path().string(), w);
    EXPECT_NO_THROW(m.validate()) << rel;
    if (rel.rfind("modern-hall/models/", 0) == 0) {
      modern_hall_models += m.triangle_count();
      ++model_files;
      continue;
    }
    auto it = expected.find(rel);
    if (it == expected.end()) {
      ADD_FAILURE() << rel << " is not in the README's table";
      continue;
    }
    ++found;
    EXPECT_EQ(m.triangle_count(), it->second) << rel;
  }
  EXPECT_EQ(found, expected.size());
  EXPECT_EQ(model_files, 19u);
  EXPECT_EQ(modern_hall_models, 30911u);
}

TEST(ObjMesh, AttributesAndUniqueVertices) {
  // No vt/vn: each used 'v' is one vertex. 72 'v' lines, 64 used (each box's bottom face
  // reuses 4 earlier ones by relative index).
  TriangleMesh box = read_obj_mesh(kScenes + "cornell-box-mcguire/CornellBox-Original.obj");
  EXPECT_EQ(box.positions.size(), 64u);
  EXPECT_TRUE(box.normals.empty());
  EXPECT_TRUE(box.uvs.empty());
  TriangleMesh derived = read_obj_mesh(kScenes + "cornell-box-bitterli/cornell-box.derived.obj");
  EXPECT_EQ(derived.normals.size(), derived.positions.size());
  EXPECT_EQ(derived.uvs.size(), derived.positions.size());
  EXPECT_FALSE(derived.normals.empty());

  TempDir dir;
  // One position used with two different uvs is two vertices; the same triple twice is one.
  const std::string p = dir.write("uv.obj",
                                  "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                  "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\nvn 0 0 1\n"
                                  "f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\nf 3/5/1 4/4/1 1/1/1\n");
  TriangleMesh m = read_obj_mesh(p);
  EXPECT_EQ(m.triangle_count(), 3u);
  EXPECT_EQ(m.positions.size(), 5u);  // (3, vt 3) and (3, vt 5) differ
  ASSERT_EQ(m.uvs.size(), 5u);
  EXPECT_EQ(m.indices[6], 4u);
  EXPECT_EQ(m.uvs[4].x, 0.5f);
  EXPECT_EQ(m.normals.size(), 5u);
}

TEST(ObjMesh, PolygonsAreFanTriangulated) {
  TempDir dir;
  const std::string p = dir.write("poly.obj", "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\ng a\nf 1 2 3 4 5\n"
                                              "g b\nf -5 -4 -3 -2\n");
  TriangleMesh m = read_obj_mesh(p);
  const std::vector<uint32_t> fan = {0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 1, 2, 0, 2, 3};
  EXPECT_EQ(m.indices, fan);  // groups merged, relative indices resolved
  EXPECT_EQ(m.positions.size(), 5u);
}

TEST(ObjMesh, CornersWithoutNormalsGetTheirFaceNormal) {
  TempDir dir;
  const std::string p =
      dir.write("partial.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0.6 0.8\nf 1//1 2//1 3//1\nf 2 4 3\n");
  Warnings w;
  TriangleMesh m = read_obj_mesh(p, w);
  ASSERT_EQ(m.positions.size(), 6u);  // the second face's corners are its own (flat) vertices
  ASSERT_EQ(m.normals.size(), 6u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(m.normals[i], Vec3(0, 0.6f, 0.8f));
  for (int i = 3; i < 6; ++i) EXPECT_EQ(m.normals[i], Vec3(0, 0, 1));
  EXPECT_TRUE(w.contains("flat-shaded")) << (w.list().empty() ? "" : w.list().front());
  EXPECT_TRUE(w.contains(p));
  // Partial uvs are dropped, with a warning.
  const std::string q = dir.write("partialuv.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\nf 1 3 2\n");
  Warnings wq;
  TriangleMesh u = read_obj_mesh(q, wq);
  EXPECT_TRUE(u.uvs.empty());
  EXPECT_EQ(u.positions.size(), 3u);
  EXPECT_TRUE(wq.contains("uvs dropped"));
}

TEST(ObjMesh, Errors) {
  TempDir dir;
  const std::string range = dir.write("range.obj", "# a triangle\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n");
  expect_error([&] { read_obj_mesh(range); }, {range, "line 6", "9"});
  const std::string rel = dir.write("rel.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n");
  expect_error([&] { read_obj_mesh(rel); }, {rel, "line 3", "-3"});
  const std::string vt = dir.write("vt.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/2\n");
  expect_error([&] { read_obj_mesh(vt); }, {vt, "line 5", "texture"});
  const std::string zero = dir.write("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  expect_error([&] { read_obj_mesh(zero); }, {zero, "line 4"});
  const std::string empty = dir.write("empty.obj", "");
  expect_error([&] { read_obj_mesh(empty); }, {empty, "no triangles"});
  const std::string points = dir.write("points.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n");
  expect_error([&] { read_obj_mesh(points); }, {points, "no triangles"});
  expect_error([&] { read_obj_mesh(dir.path("absent.obj")); }, {"absent.obj"});
  expect_error([&] { load_obj_scene(range); }, {range, "line 6"});
  expect_error([&] { load_obj_scene(empty); }, {empty, "no triangles"});
}

// ------------------------------------------------------------------------------ OBJ scene

namespace {

bool any_warning(const Scene& s, const std::string& a, const std::string& b = "") {
  for (const std::string& w : s.warnings.list())
    if (w.find(a) != std::string::npos && w.find(b) != std::string::npos) return true;
  return false;
}

// Every corner of `box` is in front of the camera and inside its horizontal and vertical fov.
void expect_frames(const Camera& cam, const AABB& box, float aspect) {
  const Transform camera_from_world = cam.world_from_camera.inverse();
  const float tx = std::tan(0.5f * cam.fov_deg * kPi / 180.f), ty = tx / aspect;
  float widest = 0;
  for (int i = 0; i < 8; ++i) {
    Vec3 p((i & 1) ? box.hi.x : box.lo.x, (i & 2) ? box.hi.y : box.lo.y, (i & 4) ? box.hi.z : box.lo.z);
    Vec3 q = camera_from_world.point(p);
    ASSERT_GT(q.z, 0.f);
    EXPECT_LE(std::abs(q.x) / q.z, tx * 1.0001f);
    EXPECT_LE(std::abs(q.y) / q.z, ty * 1.0001f);
    widest = std::max({widest, std::abs(q.x) / q.z / tx, std::abs(q.y) / q.z / ty});
  }
  EXPECT_GT(widest, 0.8f) << "the scene should fill most of the view";
}

}  // namespace

TEST(ObjScene, CornellBoxOriginal) {
  Scene s = load_obj_scene(kScenes + "cornell-box-mcguire/CornellBox-Original.obj");
  EXPECT_EQ(s.triangle_count(), 36u);
  EXPECT_EQ(s.meshes.size(), 8u);  // one per usemtl material
  EXPECT_EQ(s.bsdfs.size(), 8u);
  for (const auto& b : s.bsdfs) {
    EXPECT_TRUE(b->lobes() & kLobeDiffuse) << b->to_string();
    EXPECT_FALSE(b->lobes() & (kLobeGlossy | kLobeSpecular | kLobeTransmission)) << b->to_string();
  }
  ASSERT_EQ(s.lights.size(), 1u);
  const Light& L = *s.lights[0];
  EXPECT_EQ(L.kind(), LightKind::Area);
  const Vec3 down(0, -1, 0);
  EXPECT_EQ(L.le(down, down), RGB(17, 12, 4));
  // The quad 0.47 x 0.38 at y = 1.98 emits down: power = pi * area * L.
  EXPECT_NEAR(L.power().r, kPi * 0.47f * 0.38f * 17.f, 0.01f * L.power().r);
  int emitters = 0;
  for (const TriangleMesh& m : s.meshes) {
    EXPECT_GE(m.bsdf, 0);
    if (m.light >= 0) {
      ++emitters;
      EXPECT_EQ(m.triangle_count(), 2u);
      EXPECT_NE(m.name.find("light"), std::string::npos);
    }
  }
  EXPECT_EQ(emitters, 1);
  int left_walls = 0;
  for (const TriangleMesh& m : s.meshes)
    if (m.name.ends_with("[leftWall]")) {
      ++left_walls;
      const RGB a = s.bsdfs[size_t(m.bsdf)]->albedo(BSDFContext{});
      EXPECT_NEAR(a.r, 0.63f, 1e-5f);  // Kd 0.63 0.065 0.05
      EXPECT_NEAR(a.g, 0.065f, 1e-5f);
      EXPECT_NEAR(a.b, 0.05f, 1e-5f);
    }
  EXPECT_EQ(left_walls, 1);
  // No camera in the file: framed from +z, looking along -z, the whole box in view.
  EXPECT_TRUE(any_warning(s, "CornellBox-Original.obj", "default camera"));
  EXPECT_FALSE(any_warning(s, "constant environment"));
  const Vec3 eye = s.camera.position();
  EXPECT_NEAR(eye.x, 0.f, 0.02f);
  EXPECT_NEAR(eye.y, 1.f, 0.02f);
  EXPECT_GT(eye.z, 2.f);
  const Vec3 fwd = normalize(s.camera.world_from_camera.vector(Vec3(0, 0, 1)));
  EXPECT_NEAR(fwd.z, -1.f, 1e-4f);
  const Vec3 up = s.camera.world_from_camera.vector(Vec3(0, 1, 0));
  EXPECT_GT(up.y, 0.99f);
  AABB box;
  for (const TriangleMesh& m : s.meshes) box.expand(m.bounds());
  expect_frames(s.camera, box, 1.f);
  EXPECT_EQ(s.film.width, 512);
  EXPECT_EQ(s.film.height, 512);
  EXPECT_EQ(s.film.filter, FilterKind::Box);
  EXPECT_EQ(s.spp, 16);
  EXPECT_EQ(s.integrator.type, "path");
}

TEST(ObjScene, DerivedCameraComment) {
  Scene s = load_obj_scene(kScenes + "cornell-box-bitterli/cornell-box.derived.obj");
  EXPECT_TRUE(any_warning(s, "camera from the comment", "line 3"));
  EXPECT_EQ(s.camera.position(), Vec3(0, 1, 6.8f));
  EXPECT_FLOAT_EQ(s.camera.fov_deg, 19.5f);
  EXPECT_EQ(s.camera.fov_axis, FovAxis::Smaller);
  const Vec3 fwd = normalize(s.camera.world_from_camera.vector(Vec3(0, 0, 1)));
  EXPECT_NEAR(fwd.z, -1.f, 1e-5f);
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0]->le(Vec3(0, -1, 0), Vec3(0, -1, 0)), RGB(17, 12, 4));
  EXPECT_EQ(s.triangle_count(), 36u);
  EXPECT_EQ(s.film.width, 512);
}

TEST(ObjScene, GlossyAndGlassMaterials) {
  Scene glossy = load_obj_scene(kScenes + "cornell-box-mcguire/CornellBox-Glossy.obj");
  int phong = 0;
  for (const auto& b : glossy.bsdfs) phong += (b->lobes() & kLobeGlossy) && (b->lobes() & kLobeDiffuse);
  EXPECT_EQ(phong, 2);  // floor (Ks 0.3, Ns 80) and spheres (Ks 0.7, Ns 32)
  ASSERT_EQ(glossy.lights.size(), 1u);
  EXPECT_EQ(glossy.lights[0]->le(Vec3(0, -1, 0), Vec3(0, -1, 0)), RGB(10, 10, 10));

  Scene water = load_obj_scene(kScenes + "cornell-box-mcguire/CornellBox-Water.obj");
  int glass = 0;
  for (const auto& b : water.bsdfs) glass += (b->lobes() & kLobeTransmission) != 0;
  EXPECT_EQ(glass, 2);  // "water" (illum 7, Ni 1.33) and "rightSphere" (illum 7, Ni 2.5)
}

TEST(ObjScene, DerivedConductorsAndLights) {
  Scene s = load_obj_scene(kScenes + "veach-mis/veach-mis.derived.obj");
  EXPECT_EQ(s.triangle_count(), 6676u);
  EXPECT_EQ(s.lights.size(), 3u);  // three sphere emitters, one material each
  int conductors = 0;
  for (const auto& b : s.bsdfs)
    conductors += (b->lobes() & kLobeGlossy) && !(b->lobes() & (kLobeDiffuse | kLobeTransmission));
  EXPECT_EQ(conductors, 4);  // Smooth, Glossy, Rough, SuperRough: Pm 1, alpha = Pr^2 > 0
  EXPECT_TRUE(any_warning(s, "camera from the comment"));
  EXPECT_FALSE(any_warning(s, "constant environment"));
}

TEST(ObjScene, ModernHallTexturesAndGlass) {
  Scene s = load_obj_scene(kScenes + "modern-hall/modern-hall.derived.obj");
  EXPECT_EQ(s.triangle_count(), 31247u);
  EXPECT_EQ(s.lights.size(), 4u);  // 13 lights in the source, 4 distinct emitter materials
  EXPECT_FALSE(any_warning(s, "not loaded")) << "every map_Kd of the derived MTL exists";
  int glass = 0;
  for (const auto& b : s.bsdfs) glass += (b->lobes() & kLobeTransmission) != 0;
  EXPECT_EQ(glass, 1);
  EXPECT_FLOAT_EQ(s.camera.fov_deg, 70.f);
  EXPECT_EQ(s.camera.fov_axis, FovAxis::X);
}

TEST(ObjScene, SponzaGetsTheDefaultLight) {
  Scene s = load_obj_scene(kScenes + "sponza-dabrovic/sponza.obj");
  EXPECT_EQ(s.triangle_count(), 66447u);
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0]->kind(), LightKind::Constant);
  EXPECT_EQ(s.lights[0]->le_infinite(Vec3(0, 1, 0)), RGB(1.f));
  EXPECT_TRUE(any_warning(s, "sponza.obj", "constant environment light"));
  EXPECT_TRUE(any_warning(s, "sponza.obj", "default diffuse 0.5"));
  EXPECT_TRUE(any_warning(s, "sponza.obj", "default camera"));
  ASSERT_EQ(s.bsdfs.size(), 1u);
  AABB box;
  for (const TriangleMesh& m : s.meshes) box.expand(m.bounds());
  expect_frames(s.camera, box, 1.f);
}

TEST(ObjScene, MissingMtlAndTextureAreWarnings) {
  TempDir dir;
  const std::string quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nusemtl red\nf 1 2 3 4\n";
  const std::string p = dir.write("nomtl.obj", "mtllib missing.mtl\n" + quad);
  Scene s = load_obj_scene(p);
  EXPECT_TRUE(any_warning(s, "missing.mtl"));
  EXPECT_TRUE(any_warning(s, "default diffuse 0.5"));
  EXPECT_EQ(s.triangle_count(), 2u);
  ASSERT_EQ(s.bsdfs.size(), 1u);
  EXPECT_TRUE(s.bsdfs[0]->lobes() & kLobeDiffuse);

  dir.write("tex.mtl", "newmtl red\nKd 0.8 0.1 0.1\nmap_Kd nothere.png\nd 0.5\n");
  const std::string t = dir.write("tex.obj", "mtllib tex.mtl\n" + quad);
  Scene u = load_obj_scene(t);
  EXPECT_TRUE(any_warning(u, "nothere.png", "0.5"));
  ASSERT_EQ(u.bsdfs.size(), 1u);
  EXPECT_NEAR(u.bsdfs[0]->albedo(BSDFContext{}).g, 0.5f, 1e-3f) << "a missing texture is replaced by 0.5, not Kd";
  EXPECT_TRUE(any_warning(u, "transparency", "diffuse"));
  EXPECT_TRUE(any_warning(u, "constant environment light"));
}

TEST(ObjScene, MetalsGlassAndCameraCommentWithImageSize) {
  TempDir dir;
  dir.write("m.mtl",
            "newmtl rough\nKd 0 0 0\nKs 0.9 0.8 0.7\nPm 1\nPr 0.5\nillum 3\n"
            "newmtl mirror\nKs 0.95 0.95 0.95\nPm 1\nillum 3\n"
            "newmtl glass\nKs 1 1 1\nTf 1 1 1\nNi 1.5\nillum 7\n"
            "newmtl lamp\nKd 0 0 0\nKe 2 3 4\n");
  std::string obj = "# camera: position 0 0 5  target 0 0 0  up 0 1 0  fov 30 deg (mitsuba: horizontal axis) image 320x240\n"
                    "mtllib m.mtl\n";
  const char* mats[] = {"rough", "mirror", "glass", "lamp"};
  for (int i = 0; i < 4; ++i)
    obj += fmt::format("v {0} 0 0\nv {0}.5 0 0\nv {0} 1 0\nusemtl {1}\nf -3 -2 -1\n", i, mats[i]);
  Scene s = load_obj_scene(dir.write("m.obj", obj));
  ASSERT_EQ(s.bsdfs.size(), 4u);
  EXPECT_TRUE(s.bsdfs[0]->lobes() & kLobeGlossy);
  EXPECT_FALSE(s.bsdfs[0]->lobes() & kLobeDiffuse);
  EXPECT_TRUE(s.bsdfs[1]->is_delta());
  EXPECT_FALSE(s.bsdfs[1]->lobes() & kLobeTransmission);
  EXPECT_TRUE(s.bsdfs[2]->lobes() & kLobeTransmission);
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.meshes[3].light, 0);
  EXPECT_EQ(s.lights[0]->le(Vec3(0, 0, 1), Vec3(0, 0, 1)), RGB(2, 3, 4));
  EXPECT_EQ(s.film.width, 320);
  EXPECT_EQ(s.film.height, 240);
  EXPECT_FLOAT_EQ(s.camera.fov_deg, 30.f);
  EXPECT_EQ(s.camera.position(), Vec3(0, 0, 5));
  EXPECT_TRUE(any_warning(s, "camera from the comment", "line 1"));
}

TEST(ObjMesh, CorruptNumbersAreErrorsOrWarningsNamingTheLine) {
  // Issue 19: tinyobjloader alone read "nan" as 0, "3abc" and "3.9" as 3, and an index too
  // large for an int wrapped to a real vertex; junk lines went by without a word.
  TempDir dir;
  const std::string good = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n";
  struct Bad {
    const char* body;
    const char* needle;
  };
  for (const Bad& b : {Bad{"f 1 2 99999999999999999999\n", "line 5: index '99999999999999999999' is too large"},
                       Bad{"f 1 2 3abc\n", "line 5: '3abc' in a 'f' statement is not an index"},
                       Bad{"f 1 2 3.9\n", "line 5: '3.9' in a 'f' statement is not an index"},
                       Bad{"f 1 2/x 3\n", "line 5: 'x' in a 'f' statement is not an index"},
                       Bad{"f 1 0 3\n", "line 5: index 0"},
                       Bad{"v 1 2 three\n", "line 5: 'three' in a 'v' statement is not a number"},
                       Bad{"v 1 2\n", "line 5: 'v' needs at least 3 numbers, not 2"},
                       Bad{"vn nan 0 1\n", "line 5: 'vn' has a NaN or infinite value"}}) {
    const std::string p = dir.write("bad.obj", good + b.body);
    expect_error([&] { read_obj_mesh(p); }, {"bad.obj", b.needle});
  }
  // A NaN vertex: a warning naming the line, and its triangle dropped when the scene is built
  // (as PLY's), not kept at the origin.
  const std::string nan = dir.write("nan.obj", "v nan 5 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n");
  Warnings w;
  TriangleMesh m = read_obj_mesh(nan, w);
  ASSERT_EQ(m.triangle_count(), 2u);
  bool named = false;
  for (const auto& s : w.list()) named = named || s.find("line 1: vertex 1 has a NaN") != std::string::npos;
  EXPECT_TRUE(named);
  EXPECT_EQ(m.remove_degenerate_triangles(), 1u);
  // Junk and unknown statements: skipped, one warning with the count and the first line.
  const std::string junk = dir.write("junk.obj", good + "hello world\nf 1 2 3\nxyz 1 2\n");
  Warnings wj;
  EXPECT_EQ(read_obj_mesh(junk, wj).triangle_count(), 1u);
  bool counted = false;
  for (const auto& s : wj.list()) counted = counted || s.find("2 lines with statements that are not OBJ") != std::string::npos;
  EXPECT_TRUE(counted);
  // Signs and exponents are numbers, relative indices indices.
  const std::string ok = dir.write("ok.obj", "v +1e0 0 -0\nv 1 1.5e-1 0\nv 0 1 0\nf -3 -2 -1\n");
  EXPECT_EQ(read_obj_mesh(ok).triangle_count(), 1u);
}
