// `manylight convert`: any loaded scene written as Mitsuba XML (meshes as PLY, bitmaps as EXR
// beside it) loads back into the same scene and renders the same image with the same seed.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "core/image.h"
#include "integrators/path_tracer.h"
#include "io/loaders.h"
#include "io/mitsuba_xml_writer.h"
#include "mitsuba_xml_test_util.h"
#include "render/render_loop.h"
#include "scene/light.h"

using namespace ml;
using mlxml::expect_error;
using mlxml::TempDir;

namespace {

const std::string kShared = MANYLIGHT_SHARED_DIR;
const std::string kData = MANYLIGHT_TEST_DATA_DIR;

Image render(Scene s, int w, int h) {
  s.film.width = s.camera.width = w;
  s.film.height = s.camera.height = h;
  s.build();
  ParamSet p;
  p.set("max_depth", "6", "test");
  PathTracer pt(p);
  RenderOptions opt;
  opt.spp = 8;
  opt.seed = 5;
  RenderStats stats;
  return render_scene(s, pt, opt, stats).image;
}

// Converts `in` and checks that the XML is the same scene: counts, camera, light powers, image.
void round_trip(const std::string& in, const TempDir& dir, int w, int h) {
  Scene a = load_scene(in);
  a.build();  // convert writes the scene as built
  std::string out = dir.path("converted.xml");
  Warnings writer_warnings;
  write_mitsuba_xml(a, out, writer_warnings);
  Scene b = load_mitsuba_xml(out);
  for (const std::string& warning : b.warnings.list()) ADD_FAILURE() << in << ": the written XML warns: " << warning;
  EXPECT_EQ(b.meshes.size(), a.meshes.size());
  EXPECT_EQ(b.triangle_count(), a.triangle_count());
  ASSERT_EQ(b.lights.size(), a.lights.size());
  for (size_t i = 0; i < a.lights.size(); ++i) {
    EXPECT_EQ(b.lights[i]->kind(), a.lights[i]->kind());
    if (a.lights[i]->is_infinite()) continue;  // their power needs the built scene's radius
    EXPECT_NEAR(b.lights[i]->power().luminance(), a.lights[i]->power().luminance(),
                1e-5f * a.lights[i]->power().luminance());
  }
  // The XML loader numbers BSDFs in the order shapes first use them: compare them per mesh.
  // Bitmaps are named by their files, which differ.
  auto unnamed = [](std::string s) {
    for (size_t at; (at = s.find("name = '")) != std::string::npos;) s.erase(at, s.find('\'', at + 8) + 1 - at);
    return s;
  };
  for (size_t i = 0; i < a.meshes.size() && i < b.meshes.size(); ++i)
    EXPECT_EQ(unnamed(b.bsdfs[size_t(b.meshes[i].bsdf)]->to_string()),
              unnamed(a.bsdfs[size_t(a.meshes[i].bsdf)]->to_string())) << in;
  // The XML is read in single precision; pbrt's numbers were read in double.
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      EXPECT_NEAR(b.camera.world_from_camera.matrix()(r, c), a.camera.world_from_camera.matrix()(r, c),
                  1e-6 * (1 + std::abs(a.camera.world_from_camera.matrix()(r, c))));
  EXPECT_EQ(b.camera.fov_deg, a.camera.fov_deg);
  EXPECT_EQ(b.camera.fov_axis, a.camera.fov_axis);
  EXPECT_EQ(b.camera.aperture_radius, a.camera.aperture_radius);
  EXPECT_EQ(b.film.width, a.film.width);
  EXPECT_EQ(b.film.filter, a.film.filter);
  EXPECT_EQ(b.spp, a.spp);
  EXPECT_EQ(b.integrator.params, a.integrator.params);
  ImageErrors e = compare_images(render(std::move(b), w, h), render(std::move(a), w, h));
  EXPECT_LT(e.rel_mse, 1e-6) << in;
}

}  // namespace

TEST(Convert, PbrtCornellBoxRoundTrips) {
  TempDir dir;
  round_trip(kShared + "/scenes/cornell-box-bitterli/scene-v4.pbrt", dir, 24, 24);
}

TEST(Convert, VeachMisRoundTrips) {  // rough conductors, tessellated sphere lights
  TempDir dir;
  round_trip(kShared + "/scenes/veach-mis/scene-v4.pbrt", dir, 32, 18);
}

TEST(Convert, GltfCornellBoxRoundTrips) {
  TempDir dir;
  round_trip(kData + "/gltf/cornell-box.glb", dir, 24, 24);
}

TEST(Convert, TexturesPlasticDielectricAndEveryLightKindRoundTrip) {
  TempDir dir;
  Image tex(4, 2);
  for (int i = 0; i < 8; ++i) tex.pixels[size_t(i)] = RGB(0.1f * float(i), 0.5f, 1.f - 0.1f * float(i));
  write_image(dir.path("tex.exr"), tex);
  std::string f = dir.write(
      "scene.pbrt",
      "LookAt 0 0 5 0 0 0 0 1 0\nCamera \"perspective\" \"float fov\" 40 \"float lensradius\" 0.01 "
      "\"float focaldistance\" 5\nSampler \"independent\" \"integer pixelsamples\" 4\n"
      "PixelFilter \"triangle\" \"float xradius\" 1 \"float yradius\" 1\nWorldBegin\n"
      "Texture \"img\" \"spectrum\" \"imagemap\" \"string filename\" \"tex.exr\" \"float uscale\" 2 \"string filter\" \"point\"\n"
      "Texture \"chk\" \"spectrum\" \"checkerboard\" \"float uscale\" 8 \"float vscale\" 4 \"rgb tex1\" [1 1 0] \"rgb tex2\" [0 0 1]\n"
      "Material \"diffuse\" \"texture reflectance\" \"img\"\n"
      "Shape \"trianglemesh\" \"point3 P\" [-2 -2 0 2 -2 0 2 2 0 -2 2 0] \"point2 uv\" [0 0 1 0 1 1 0 1] "
      "\"integer indices\" [0 1 2 0 2 3]\n"
      "Material \"coateddiffuse\" \"texture reflectance\" \"chk\" \"float roughness\" 0.05\n"
      "Shape \"trianglemesh\" \"point3 P\" [-2 -2 -1 2 -2 -1 2 2 -1] \"point2 uv\" [0 0 1 0 1 1]\n"
      "Material \"dielectric\" \"float eta\" 1.33\nAttributeBegin\nTranslate 0.5 0 1\n"
      "Shape \"sphere\" \"float radius\" 0.3\nAttributeEnd\n"
      "LightSource \"point\" \"rgb I\" [3 2 1] \"point3 from\" [1 1 3]\n"
      "LightSource \"spot\" \"point3 from\" [0 0 4] \"point3 to\" [0 0 0] \"float coneangle\" 25\n"
      "LightSource \"distant\" \"point3 from\" [1 1 1] \"point3 to\" [0 0 0] \"rgb L\" [0.5 0.5 0.5]\n"
      "LightSource \"infinite\" \"rgb L\" [0.1 0.2 0.3]\n");
  round_trip(f, dir, 20, 12);
}

TEST(Convert, CommandWritesTheXmlAndItsFilesAndRefusesOtherExtensions) {
  TempDir dir;
  std::string out = dir.path("box.xml");
  std::string cmd = std::string(MANYLIGHT_BINARY) + " convert " + kData + "/gltf/cornell-box.gltf -o " + out + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_TRUE(std::filesystem::is_regular_file(out));
  EXPECT_TRUE(std::filesystem::is_regular_file(dir.path("box-files/mesh_0000.ply")));
  Scene s = load_scene(out);
  EXPECT_EQ(s.triangle_count(), 36u);
  Scene a = load_scene(kData + "/gltf/cornell-box.gltf");
  a.build();
  expect_error([&] { Warnings w; write_mitsuba_xml(a, dir.path("box.txt"), w); }, {"box.txt", "must end in .xml"});
  expect_error([&] { Warnings w; write_mitsuba_xml(a, dir.path("nowhere/box.xml"), w); }, {"nowhere"});
}
