// The glTF 2.0 loader: the Cornell box of tests/data/gltf (written by make_cornell_box.py) in
// .gltf and .glb renders the image of the Mitsuba XML version; node transforms, materials,
// KHR_lights_punctual and the default camera on a small file written here; malformed
// accessors, buffers and hierarchies are errors naming the file and what is wrong.
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/image.h"
#include "integrators/path_tracer.h"
#include "io/loaders.h"
#include "mitsuba_xml_test_util.h"
#include "render/render_loop.h"
#include "scene/light.h"

using namespace ml;
using mlxml::expect_error;
using mlxml::TempDir;

namespace {

const std::string kData = MANYLIGHT_TEST_DATA_DIR;
const std::string kShared = MANYLIGHT_SHARED_DIR;

Image render_path(Scene& s, int spp, uint64_t seed) {
  s.film.width = s.film.height = s.camera.width = s.camera.height = 32;
  s.film.filter = FilterKind::Box;
  s.film.filter_radius = 0.5f;
  s.build();
  ParamSet p;
  p.set("max_depth", "34", "test");
  PathTracer pt(p);
  RenderOptions opt;
  opt.spp = spp;
  opt.seed = seed;
  RenderStats stats;
  return render_scene(s, pt, opt, stats).image;
}

std::string base64(const std::vector<unsigned char>& b) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < b.size(); i += 3) {
    uint32_t v = uint32_t(b[i]) << 16 | (i + 1 < b.size() ? uint32_t(b[i + 1]) << 8 : 0) | (i + 2 < b.size() ? b[i + 2] : 0);
    out += t[v >> 18 & 63];
    out += t[v >> 12 & 63];
    out += i + 1 < b.size() ? t[v >> 6 & 63] : '=';
    out += i + 2 < b.size() ? t[v & 63] : '=';
  }
  return out;
}

// One triangle (positions, normals, uvs as floats, then 3 unsigned-short indices) in a buffer.
std::vector<unsigned char> triangle_buffer() {
  const float p[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 0, 1};
  const uint16_t idx[] = {0, 1, 2, 3};  // the 4th is read only by a count-4 accessor: out of range
  std::vector<unsigned char> b(sizeof p + sizeof idx);
  std::memcpy(b.data(), p, sizeof p);
  std::memcpy(b.data() + sizeof p, idx, sizeof idx);
  return b;
}

// A glTF document around the triangle; `nodes`, `extra` (more top-level members) and the
// index accessor's count are the test's.
std::string triangle_gltf(const std::string& nodes, const std::string& extra, int index_count = 3) {
  std::vector<unsigned char> b = triangle_buffer();
  return fmt::format(R"({{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}], "nodes": {},
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}}, "indices": 3, "material": 0}}]}}],
  "materials": [{{"pbrMetallicRoughness": {{"baseColorFactor": [0.8, 0.6, 0.4, 1], "metallicFactor": 0.5, "roughnessFactor": 0.3}},
                  "doubleSided": true}}],
  "buffers": [{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{}"}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 36}}, {{"buffer": 0, "byteOffset": 36, "byteLength": 36}},
                  {{"buffer": 0, "byteOffset": 72, "byteLength": 24}}, {{"buffer": 0, "byteOffset": 112, "byteLength": 8}}],
  "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]}},
                {{"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"}},
                {{"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"}},
                {{"bufferView": 3, "componentType": 5123, "count": {}, "type": "SCALAR"}}]{}}})",
                     nodes, b.size(), base64(b), index_count, extra);
}

}  // namespace

TEST(Gltf, CornellBoxRendersTheImageOfTheXmlScene) {
  Scene g = load_scene(kData + "/gltf/cornell-box.gltf");
  Scene glb = load_scene(kData + "/gltf/cornell-box.glb");
  Scene x = load_mitsuba_xml(kShared + "/references/cornell-box/scene.xml");
  EXPECT_EQ(g.triangle_count(), x.triangle_count());
  EXPECT_EQ(glb.triangle_count(), x.triangle_count());
  for (const Vec3& v : {Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(0, 1, 0)})
    EXPECT_NEAR(length(g.camera.world_from_camera.point(v) - x.camera.world_from_camera.point(v)), 0.f, 1e-5f);
  ASSERT_EQ(g.lights.size(), 1u);
  RGB pg = g.lights[0]->power(), px = x.lights[0]->power();
  EXPECT_NEAR(pg.r / px.r, 1.f, 1e-4f);
  EXPECT_NEAR(pg.b / px.b, 1.f, 1e-4f);
  // The same seed traces the same paths: the images agree far below another seed's noise.
  Image a = render_path(g, 32, 3), b = render_path(glb, 32, 3), c = render_path(x, 32, 3), d = render_path(x, 32, 4);
  double same = compare_images(a, c).rel_mse, noise = compare_images(d, c).rel_mse;
  EXPECT_LT(same, 0.01 * noise) << "glTF vs XML " << same << ", XML two seeds " << noise;
  EXPECT_EQ(compare_images(a, b).rel_mse, 0.0);  // .gltf and .glb: the same scene
}

TEST(Gltf, NodeTransformsMaterialsPunctualLightsAndTheDefaultCamera) {
  TempDir dir;
  // Node 0 translates by (0, 0, -2) and holds node 1: scale 2, rotated 90 deg about z, the mesh.
  std::string nodes = R"([{"translation": [0, 0, -2], "children": [1, 2, 3, 4]},
      {"mesh": 0, "scale": [2, 2, 2], "rotation": [0, 0, 0.7071068, 0.7071068]},
      {"translation": [0, 3, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
      {"rotation": [-0.7071068, 0, 0, 0.7071068], "extensions": {"KHR_lights_punctual": {"light": 1}}},
      {"extensions": {"KHR_lights_punctual": {"light": 2}}}])";
  std::string lights = R"(, "extensionsUsed": ["KHR_lights_punctual"], "extensions": {"KHR_lights_punctual": {"lights": [
      {"type": "point", "color": [1, 0.5, 0.25], "intensity": 4},
      {"type": "spot", "intensity": 2, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}},
      {"type": "directional", "intensity": 3}]}})";
  std::string f = dir.write("scene.gltf", triangle_gltf(nodes, lights));
  Scene s = load_scene(f);
  ASSERT_EQ(s.meshes.size(), 1u);
  const TriangleMesh& m = s.meshes[0];
  // (1, 0, 0) -> rotated to (0, 1, 0) -> scaled (0, 2, 0) -> translated (0, 2, -2).
  EXPECT_NEAR(length(m.positions[1] - Vec3(0, 2, -2)), 0.f, 1e-5f);
  EXPECT_NEAR(m.uvs[2].y, 0.f, 1e-6f);  // glTF v = 1 is our v = 0
  EXPECT_NE(s.bsdfs[size_t(m.bsdf)]->to_string().find("TwoSided[Principled"), std::string::npos)
      << s.bsdfs[size_t(m.bsdf)]->to_string();
  ASSERT_EQ(s.lights.size(), 3u);
  EXPECT_EQ(s.lights[0]->kind(), LightKind::Point);
  EXPECT_NEAR(s.lights[0]->power().r, 4.f * kPi * 4.f, 1e-3f);  // 4 pi I
  EXPECT_EQ(s.lights[1]->kind(), LightKind::Spot);
  EXPECT_EQ(s.lights[2]->kind(), LightKind::Directional);
  // The point light sits at (0, 3, -2): sampled from the origin it lies up and behind.
  LightSampleLi li = s.lights[0]->sample_li(Vec3(0.f), Vec2(0.5f, 0.5f));
  EXPECT_NEAR(length(li.p - Vec3(0, 3, -2)), 0.f, 1e-5f);
  // The directional light points along its node's -z.
  LightSampleLi ld = s.lights[2]->sample_li(Vec3(0.f), Vec2(0.5f, 0.5f));
  EXPECT_NEAR(ld.wi.z, 1.f, 1e-5f);
  bool default_camera = false;
  for (const std::string& w : s.warnings.list()) default_camera |= w.find("no camera; default camera") != std::string::npos;
  EXPECT_TRUE(default_camera);
  s.film.width = s.film.height = 8;
  s.camera.width = s.camera.height = 8;
  s.build();  // renderable
}

TEST(Gltf, MalformedFilesAreErrorsNamingWhatIsWrong) {
  TempDir dir;
  std::string nodes = R"([{"mesh": 0}])";
  // An index beyond the three vertices.
  std::string bad_index = triangle_gltf(nodes, "", 4);
  std::string f1 = dir.write("index.gltf", bad_index);
  expect_error([&] { load_gltf(f1); }, {f1, "accessor 3 (indices)", "index 3 is out of range"});
  std::string f2 = dir.write("json.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [");
  expect_error([&] { load_gltf(f2); }, {f2, "not a valid glTF"});
  std::string cyc = triangle_gltf(R"([{"children": [1]}, {"children": [0]}])", "");
  std::string f3 = dir.write("cycle.gltf", cyc);
  expect_error([&] { load_gltf(f3); }, {f3, "cycle"});
  std::string big = triangle_gltf(nodes, "");
  const std::string view3 = "\"byteOffset\": 112, \"byteLength\": 8";
  size_t at = big.find(view3);
  ASSERT_NE(at, std::string::npos);
  big.replace(at, view3.size(), "\"byteOffset\": 112, \"byteLength\": 80");
  std::string f4 = dir.write("view.gltf", big);
  expect_error([&] { load_gltf(f4); }, {f4, "exceeds the buffer"});
  std::string f5 = dir.write("missing.gltf", R"({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 4, "uri": "nothere.bin"}]})");
  expect_error([&] { load_gltf(f5); }, {f5, "nothere.bin"});
}
