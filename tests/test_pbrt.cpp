// The pbrt-v4 loader: syntax errors and warnings with file and line, the transform and
// orientation conventions, materials, lights and instancing (small scenes written here), and the
// shared pbrt scenes: each loads and renders, and the Cornell box matches the Cycles reference
// and the Mitsuba XML version of the same scene.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "core/image.h"
#include "image_test_util.h"
#include "integrators/path_tracer.h"
#include "io/loaders.h"
#include "mitsuba_xml_test_util.h"
#include "render/render_loop.h"
#include "scene/light.h"

using namespace ml;
using mlxml::expect_error;
using mlxml::TempDir;

namespace {

const std::string kShared = MANYLIGHT_SHARED_DIR;

const char* kCamera = "LookAt 0 0 5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 45\n"
                      "Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 8\nWorldBegin\n";

std::string quad(float z = 0.f) {
  return fmt::format("Shape \"trianglemesh\" \"point3 P\" [-1 -1 {0} 1 -1 {0} 1 1 {0} -1 1 {0}] "
                     "\"integer indices\" [0 1 2 0 2 3]\n", z);
}

bool has_warning(const Scene& s, const std::string& a, const std::string& b = "") {
  for (const std::string& w : s.warnings.list())
    if (w.find(a) != std::string::npos && w.find(b) != std::string::npos) return true;
  return false;
}

Image render_path(Scene& s, int spp, int max_depth, uint64_t seed = 1) {
  s.build();
  ParamSet p;
  p.set("max_depth", std::to_string(max_depth), "test");
  PathTracer pt(p);
  RenderOptions opt;
  opt.spp = spp;
  opt.seed = seed;
  RenderStats stats;
  return render_scene(s, pt, opt, stats).image;
}

}  // namespace

// ---- syntax errors: file and line -------------------------------------------------------------

TEST(Pbrt, SyntaxErrorsNameFileAndLine) {
  TempDir dir;
  struct Case {
    std::string text, needle;
    int line;
  };
  const Case cases[] = {
      {"WorldBegin\n\nFrobnicate 1\n", "unknown directive 'Frobnicate'", 3},
      {"WorldBegin\nShape \"sphere\" \"float radius [1]\n", "string must end on its line", 2},
      {"WorldBegin\nShape \"sphere\" \"float radius\" [ 1\n", "missing ]", 2},
      {"WorldBegin\nTranslate 1 2\n", "Translate needs 3 numbers", 2},
      {"WorldBegin\n\nShape \"sphere\" \"flot radius\" 1\n", "unknown type 'flot'", 3},
      {"WorldBegin\nMaterial \"diffuse\"\n  \"rgb reflectance\" [0.5 0.5]\n", "not a multiple of 3", 3},
      {"WorldBegin\nShape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0]\n \"integer indices\" [0 1 3]\n",
       "index 3 is out of range", 3},
      {"WorldBegin\nNamedMaterial \"nowhere\"\n", "no material named 'nowhere'", 2},
      {"WorldBegin\nAttributeEnd\n", "without a matching begin", 2},
      {"WorldBegin\nShape \"sphere\" \"float radius\" \"big\"\n", "expected numbers, not strings", 2},
      {"WorldBegin\nShape \"sphere\" \"float radius\" -1\n", "radius -1 must be positive", 2},
      {"WorldBegin\nShape \"plymesh\" \"string filename\" \"missing.ply\"\n", "not found", 2},
      {"WorldBegin\n\"sphere\"\n", "expected a directive", 2},
      {"WorldBegin\nObjectInstance \"ghost\"\n", "no object named 'ghost'", 2},
      {"Transform [1 0 0 0 0 1 0 0 0 0 0 0 0 0 0 1]\n", "Transform", 1},  // singular
      {"WorldBegin\nMaterial \"diffuse\" \"bool x\" \"maybe\"\n", "", 2},
      {"WorldBegin\nScale 1 0 1\n", "Scale by zero", 2},
      {"WorldBegin\nTranslate 1e39 0 0\n", "expected a number", 2},
  };
  for (const Case& c : cases) {
    std::string f = dir.write("scene.pbrt", c.text);
    std::string where = fmt::format("{}:{}:", f, c.line);
    if (c.needle.empty()) {  // parses, but the value is checked only when read: not an error then
      EXPECT_NO_THROW(load_pbrt(f)) << c.text;
      continue;
    }
    expect_error([&] { load_pbrt(f); }, {where, c.needle});
  }
}

TEST(Pbrt, IncludeIsRelativeToTheSceneAndCyclesAreErrors) {
  TempDir dir;
  dir.write("parts/geometry.pbrt", "Material \"diffuse\"\n" + quad());
  std::string main = dir.write("scene.pbrt", std::string(kCamera) + "Include \"parts/geometry.pbrt\"\n");
  Scene s = load_pbrt(main);
  EXPECT_EQ(s.meshes.size(), 1u);
  EXPECT_NE(s.meshes[0].name.find("geometry.pbrt:2"), std::string::npos) << s.meshes[0].name;
  std::string loop = dir.write("loop.pbrt", "WorldBegin\nInclude \"loop.pbrt\"\n");
  expect_error([&] { load_pbrt(loop); }, {loop + ":2:", "includes itself"});
  std::string missing = dir.write("missing.pbrt", "WorldBegin\n\nImport \"nothere.pbrt\"\n");
  expect_error([&] { load_pbrt(missing); }, {missing + ":3:", "nothere.pbrt"});
}

// ---- warnings: file and line --------------------------------------------------------------------

TEST(Pbrt, ApproximationsAreWarnedWithFileAndLine) {
  TempDir dir;
  std::string f = dir.write("scene.pbrt", std::string(kCamera) +
                                              "Material \"coateddiffuse\" \"rgb reflectance\" [0.5 0.4 0.3]\n"  // 5
                                              "  \"float roughness\" 0.1 \"float thickness\" 0.02\n"            // 6
                                              + quad() +                                                       // 7
                                              "Shape \"cylinder\" \"float radius\" 1\n"                        // 8
                                              "Material \"diffuse\" \"float sparkle\" 3\n"                     // 9
                                              "MakeNamedMedium \"fog\" \"string type\" \"homogeneous\"\n"      // 10
                                              "LightSource \"goniometric\"\n");                                // 11
  Scene s = load_pbrt(f);
  EXPECT_TRUE(has_warning(s, f + ":5:", "coateddiffuse"));
  EXPECT_TRUE(has_warning(s, f + ":8:", "'cylinder' is not supported"));
  EXPECT_TRUE(has_warning(s, f + ":9:", "\"float sparkle\" is not supported"));
  EXPECT_TRUE(has_warning(s, f + ":10:", "media"));
  EXPECT_TRUE(has_warning(s, f + ":11:", "'goniometric'"));
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_NE(s.bsdfs[size_t(s.meshes[0].bsdf)]->to_string().find("RoughPlastic"), std::string::npos)
      << s.bsdfs[size_t(s.meshes[0].bsdf)]->to_string();
}

// ---- conventions ---------------------------------------------------------------------------------

TEST(Pbrt, CameraIsMirroredIntoOurConventionAndFovSpansTheShorterAxis) {
  TempDir dir;
  // pbrt: +x of camera space, cross(up, dir) for LookAt, is image-right. Looking down -z with
  // y up that is world -x, so a quad at world x > 0 appears on the left (pbrt's left-handed
  // convention; exporters from right-handed tools add Scale -1 1 1).
  std::string f = dir.write("scene.pbrt", std::string(kCamera) + "AttributeBegin\nTranslate 1.5 0 0\n"
                                              "Scale 0.5 0.5 0.5\n" + quad() + "AttributeEnd\n");
  Scene s = load_pbrt(f);
  EXPECT_EQ(s.film.width, 16);
  EXPECT_EQ(s.film.height, 8);
  EXPECT_EQ(s.camera.fov_axis, FovAxis::Smaller);
  EXPECT_FLOAT_EQ(s.camera.fov_deg, 45.f);
  Vec3 pos = s.camera.position();
  EXPECT_NEAR(pos.z, 5.f, 1e-5f);
  s.build();
  SurfaceInteraction si;
  int hits_right = 0, hits_left = 0;
  for (int x = 0; x < 16; ++x) {
    Ray r = s.camera.generate_ray(Vec2(float(x) + 0.5f, 4.f), Vec2(0.5f, 0.5f));
    if (s.intersect(r, si)) (x >= 8 ? hits_right : hits_left)++;
  }
  EXPECT_GT(hits_left, 0);
  EXPECT_EQ(hits_right, 0);
  AABB b = s.meshes[0].bounds();
  EXPECT_NEAR(b.lo.x, 1.f, 1e-5f);
  EXPECT_NEAR(b.hi.x, 2.f, 1e-5f);
}

TEST(Pbrt, OrientationFollowsWindingReverseOrientationAndNormals) {
  TempDir dir;
  std::string f = dir.write("scene.pbrt", std::string(kCamera) + quad() +                          // +z by winding
                                              "AttributeBegin\nReverseOrientation\n" + quad() + "AttributeEnd\n"
                                              "AttributeBegin\nScale 1 1 -1\n" + quad() + "AttributeEnd\n"  // mirror
                                              "Shape \"trianglemesh\" \"point3 P\" [-1 -1 0 1 -1 0 1 1 0] "
                                              "\"normal N\" [0 0 -1 0 0 -1 0 0 -1]\n");
  Scene s = load_pbrt(f);
  ASSERT_EQ(s.meshes.size(), 4u);
  EXPECT_GT(s.meshes[0].face_normal(0).z, 0.f);
  EXPECT_LT(s.meshes[1].face_normal(0).z, 0.f);
  // pbrt: a handedness-swapping transform turns the winding normal so that it is the
  // transformed normal: +z mirrored in z is -z.
  EXPECT_LT(s.meshes[2].face_normal(0).z, 0.f);
  EXPECT_LT(s.meshes[3].face_normal(0).z, 0.f);  // faces turned to agree with N
}

TEST(Pbrt, NamedMaterialsTexturesLightsAndInstances) {
  TempDir dir;
  std::string f = dir.write(
      "scene.pbrt",
      std::string(kCamera) +
          "Texture \"checks\" \"spectrum\" \"checkerboard\" \"rgb tex1\" [1 0 0] \"rgb tex2\" [0 0 1] "
          "\"float uscale\" 4 \"float vscale\" 4\n"
          "MakeNamedMaterial \"red\" \"string type\" \"diffuse\" \"texture reflectance\" \"checks\"\n"
          "MakeNamedMaterial \"gold\" \"string type\" \"conductor\" \"spectrum eta\" \"metal-Au-eta\" "
          "\"spectrum k\" \"metal-Au-k\" \"float roughness\" 0.04\n"
          "MakeNamedMaterial \"glass\" \"string type\" \"dielectric\" \"spectrum eta\" \"glass-BK7\"\n"
          "ObjectBegin \"tile\"\nNamedMaterial \"gold\"\n" + quad() + "ObjectEnd\n"
          "AttributeBegin\nTranslate 3 0 0\nObjectInstance \"tile\"\nAttributeEnd\n"
          "AttributeBegin\nTranslate -3 0 0\nObjectInstance \"tile\"\nAttributeEnd\n"
          "NamedMaterial \"red\"\n" + quad(-1.f) +
          "AttributeBegin\nAreaLightSource \"diffuse\" \"blackbody L\" 6500 \"float scale\" 2\n"
          "Translate 0 0 2\nShape \"disk\" \"float radius\" 0.5\nAttributeEnd\n"
          "LightSource \"point\" \"rgb I\" [1 2 3] \"point3 from\" [0 4 0] \"float scale\" 2\n"
          "LightSource \"spot\" \"point3 from\" [0 0 4] \"point3 to\" [0 0 0] \"float coneangle\" 20\n"
          "LightSource \"distant\" \"point3 from\" [0 1 0] \"point3 to\" [0 0 0]\n");
  Scene s = load_pbrt(f);
  ASSERT_EQ(s.meshes.size(), 4u);  // two instances, the red quad, the disk
  EXPECT_NEAR(s.meshes[0].bounds().center().x, 3.f, 1e-5f);
  EXPECT_NEAR(s.meshes[1].bounds().center().x, -3.f, 1e-5f);
  EXPECT_EQ(s.meshes[0].bsdf, s.meshes[1].bsdf);
  std::string gold = s.bsdfs[size_t(s.meshes[0].bsdf)]->to_string();
  EXPECT_NE(gold.find("alpha_u=0.2"), std::string::npos) << gold;  // sqrt(0.04): remaproughness
  std::string red = s.bsdfs[size_t(s.meshes[2].bsdf)]->to_string();
  EXPECT_NE(red.find("Checker"), std::string::npos) << red;
  ASSERT_EQ(s.lights.size(), 4u);
  EXPECT_EQ(s.meshes[3].light, 0);
  // A blackbody has luminance 1 before "scale" (pbrt-v4): power = pi A L.
  float area = s.meshes[3].surface_area();
  EXPECT_NEAR(s.lights[0]->power().luminance(), kPi * area * 2.f, 0.02f * kPi * area * 2.f);
  RGB bb = s.lights[0]->power() / (kPi * area * 2.f);
  EXPECT_GT(bb.b, bb.r * 0.8f);  // 6500 K is close to white
  EXPECT_LT(bb.b, bb.r * 1.25f);
  EXPECT_EQ(s.lights[1]->kind(), LightKind::Point);
  EXPECT_NEAR(s.lights[1]->power().g, 4.f * kPi * 4.f, 1e-3f);  // 4 pi I, I = 2 * 2
  EXPECT_EQ(s.lights[3]->kind(), LightKind::Directional);
}

// ---- the shared pbrt-v4 scenes -------------------------------------------------------------------

TEST(PbrtScenes, CornellBoxMatchesTheCyclesReferenceAndTheXmlScene) {
  Scene s = load_pbrt(kShared + "/scenes/cornell-box-bitterli/scene-v4.pbrt");
  for (const std::string& w : s.warnings.list())
    EXPECT_NE(w.find("Sampler"), std::string::npos) << "unexpected warning: " << w;
  Scene x = load_mitsuba_xml(kShared + "/references/cornell-box/scene.xml");
  // The same camera: position, direction, image-left, horizontal field of view (square film).
  for (const Vec3& v : {Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(0, 1, 0)}) {
    Vec3 a = s.camera.world_from_camera.point(v), b = x.camera.world_from_camera.point(v);
    EXPECT_NEAR(length(a - b), 0.f, 1e-5f);
  }
  EXPECT_FLOAT_EQ(s.camera.fov_deg, x.camera.fov_deg);
  EXPECT_EQ(s.triangle_count(), x.triangle_count());
  // 32 x 32 box-filtered pixels against the 256^2 reference's 8 x 8 block means (as
  // test_path_tracer's XML test): the pbrt film's triangle filter is replaced by a box.
  const int n = 32;
  Image ref = test::box_downsample(read_image(kShared + "/references/cornell-box/reference.exr"), 256 / n);
  for (Scene* sc : {&s, &x}) {
    sc->film.width = sc->film.height = n;
    sc->film.filter = FilterKind::Box;
    sc->film.filter_radius = 0.5f;
  }
  Image img = render_path(s, 512, 34, 1);
  ImageErrors e = compare_images(img, ref);
  // Our noise at 512 spp is 4e-4 to 6e-4 relMSE here (the light's edge pixels); the masked
  // mean below catches a bias of 1.5%.
  EXPECT_LT(e.rel_mse, 1e-3) << "pbrt vs Cycles";
  RGB m = test::masked_mean(img, ref, 0.8f), mr = test::masked_mean(ref, ref, 0.8f);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[c] / mr[c], 1.0, 0.015) << "channel " << c;
  // Against the XML scene with the same seed: the same paths up to rounding, so the difference
  // is far below the noise of another seed.
  Image a = render_path(s, 32, 34, 7), b = render_path(x, 32, 34, 7), c = render_path(x, 32, 34, 8);
  double same = compare_images(a, b).rel_mse, noise = compare_images(c, b).rel_mse;
  EXPECT_LT(same, 0.5 * noise) << "pbrt vs XML, same seed " << same << "; XML, two seeds " << noise;
  std::printf("cornell box: pbrt vs Cycles relMSE %.3g (512 spp); pbrt vs XML %.3g, XML vs XML %.3g (32 spp)\n",
              e.rel_mse, same, noise);
}

TEST(PbrtScenes, VeachMisLoadsWithItsThreeSphereLightsAndRenders) {
  Scene s = load_pbrt(kShared + "/scenes/veach-mis/scene-v4.pbrt");
  ASSERT_EQ(s.lights.size(), 3u);
  // shared/scenes/README.md: equal power, r = 1, 0.5, 0.05 with L = 7.59909, 30.3964, 3039.64.
  for (int i = 1; i < 3; ++i)
    EXPECT_NEAR(s.lights[size_t(i)]->power().g / s.lights[0]->power().g, 1.f, 0.01f);
  Vec3 pos = s.camera.position(), dir = normalize(s.camera.world_from_camera.vector(Vec3(0, 0, 1)));
  EXPECT_NEAR(length(pos - Vec3(28.2792f, 3.5f, 0.f)), 0.f, 1e-3f);
  EXPECT_NEAR(dir.x, -1.f, 1e-4f);
  EXPECT_FLOAT_EQ(s.camera.fov_deg, 20.114292f);
  EXPECT_EQ(s.integrator.params.at("max_depth"), "4");  // pbrt maxdepth 3
  s.film.width = 32;
  s.film.height = 18;
  s.camera.width = 32;
  s.camera.height = 18;
  Image img = render_path(s, 4, 4);
  RGB mean = img.mean();
  EXPECT_GT(mean.luminance(), 0.01f);
  EXPECT_TRUE(std::isfinite(mean.luminance()));
}

TEST(PbrtScenes, VeachAjarHasTheXmlScenesCameraAndGeometryAndRenders) {
  Scene s = load_pbrt(kShared + "/scenes/veach-ajar/scene-v4.pbrt");
  EXPECT_TRUE(has_warning(s, "landscape-with-a-lake.tga' not found", "landscape-with-a-lake.jpg"));
  // shared/scenes/README.md (and scene.xml, checked by hand: loading it too doubles the time).
  Vec3 pos = s.camera.position(), dir = normalize(s.camera.world_from_camera.vector(Vec3(0, 0, 1)));
  Vec3 up = normalize(s.camera.world_from_camera.vector(Vec3(0, 1, 0)));
  EXPECT_NEAR(length(pos - Vec3(4.05402f, 1.61647f, -2.30652f)), 0.f, 1e-4f);
  EXPECT_NEAR(length(dir - Vec3(-0.990015f, -0.032298f, -0.137213f)), 0.f, 1e-4f);
  EXPECT_NEAR(length(up - Vec3(-0.031992f, 0.999478f, -0.004434f)), 0.f, 1e-4f);
  s.camera.update();
  EXPECT_NEAR(s.camera.fov_x_deg(), 60.f, 1e-3f);  // = scene.xml's fov 60 along x
  EXPECT_EQ(s.triangle_count(), 382690u);
  ASSERT_EQ(s.lights.size(), 1u);
  s.film.width = s.camera.width = 32;
  s.film.height = s.camera.height = 18;
  Image img = render_path(s, 4, 6);
  EXPECT_GT(img.mean().luminance(), 0.f);  // all its light is indirect, through the door gap
}

TEST(PbrtScenes, MissingFilesOfTheModernHallPbrtAreErrorsAtTheirLine) {
  // shared/scenes/README.md: reference-pbrt-v4 names PLY/TGA files that are not shipped.
  expect_error([] { load_scene(kShared + "/scenes/modern-hall/reference-pbrt-v4/scene-v4.pbrt"); },
               {"scene-v4.pbrt:21:", "wood5.tga", "not found"});
}
