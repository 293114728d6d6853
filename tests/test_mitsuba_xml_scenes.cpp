// The Mitsuba XML loader on the shared scenes (../shared): counts against
// shared/scenes/README.md, cameras, films, lights and materials; -D overriding <default>; the
// built-in Cornell box equal to its reference XML.
#include <cmath>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "io/loaders.h"
#include "mitsuba_xml_test_util.h"
#include "scene/light.h"

using namespace ml;
using mlxml::bsdf_kind;
using mlxml::find_warning;

namespace {

const std::string kShared = MANYLIGHT_SHARED_DIR;

std::map<std::string, int> kinds(const Scene& s) {
  std::map<std::string, int> k;
  for (const BSDFRef& b : s.bsdfs) ++k[bsdf_kind(*b)];
  return k;
}

void expect_vec(const Vec3& a, const Vec3& b, float tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

Vec3 centroid(const TriangleMesh& m) {
  Vec3 c(0.f);
  for (const Vec3& p : m.positions) c += p;
  return c / float(m.positions.size());
}

}  // namespace

TEST(MitsubaXmlScenes, CornellBoxReference) {
  Scene s = load_mitsuba_xml(kShared + "/references/cornell-box/scene.xml");
  for (const std::string& w : s.warnings.list()) ADD_FAILURE() << "unexpected warning: " << w;
  EXPECT_EQ(s.meshes.size(), 8u);
  EXPECT_EQ(s.triangle_count(), 36u);
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0]->kind(), LightKind::Area);
  EXPECT_EQ(s.meshes.back().light, 0);
  // The light quad is 0.47 x 0.38: power = pi A L.
  RGB power = s.lights[0]->power();
  EXPECT_NEAR(power.r, kPi * 0.47f * 0.38f * 17.f, 1e-3f);
  EXPECT_NEAR(power.b, kPi * 0.47f * 0.38f * 4.f, 1e-3f);
  EXPECT_EQ(kinds(s), (std::map<std::string, int>{{"Diffuse", 4}}));  // white, red, green, black
  EXPECT_EQ(s.meshes[0].bsdf, s.meshes[1].bsdf);                      // both <ref id="white"/>
  for (const TriangleMesh& m : s.meshes) EXPECT_TRUE(m.normals.empty()) << m.name;  // faceNormals
  expect_vec(s.camera.position(), Vec3(0.f, 1.f, 6.8f), 1e-5f);
  expect_vec(normalize(s.camera.world_from_camera.vector(Vec3(0, 0, 1))), Vec3(0.f, 0.f, -1.f), 1e-6f);
  EXPECT_FLOAT_EQ(s.camera.fov_deg, 19.5f);
  EXPECT_EQ(s.camera.fov_axis, FovAxis::X);
  EXPECT_FLOAT_EQ(s.camera.near_clip, 0.01f);
  EXPECT_FLOAT_EQ(s.camera.far_clip, 10000.f);
  EXPECT_EQ(s.film.width, 256);
  EXPECT_EQ(s.film.height, 256);
  EXPECT_EQ(s.film.filter, FilterKind::Box);
  EXPECT_FLOAT_EQ(s.film.filter_radius, 0.5f);
  EXPECT_EQ(s.spp, 8192);
  EXPECT_EQ(s.integrator.type, "path");
  EXPECT_EQ(s.integrator.params, (std::map<std::string, std::string>{{"max_depth", "34"}}));  // maxDepth
  s.build();
  SurfaceInteraction si;
  Ray r = s.camera.generate_ray(Vec2(128.f, 128.f), Vec2(0.5f, 0.5f));
  ASSERT_TRUE(s.intersect(r, si));  // the centre pixel sees the tall box
  EXPECT_EQ(s.meshes[si.mesh].name, "meshes/tallbox.obj");
  r = s.camera.generate_ray(Vec2(128.f, 40.f), Vec2(0.5f, 0.5f));
  ASSERT_TRUE(s.intersect(r, si));  // higher up: over the box to the back wall at z = -1
  EXPECT_NEAR(si.p.z, -1.f, 1e-4f);
}

TEST(MitsubaXmlScenes, BuiltinCornellBoxEqualsTheReferenceXml) {
  Scene xml = load_mitsuba_xml(kShared + "/references/cornell-box/scene.xml");
  Scene box = builtin_cornell_box();
  EXPECT_EQ(box.source, "built-in Cornell box");
  EXPECT_TRUE(box.warnings.list().empty());
  ASSERT_EQ(box.meshes.size(), xml.meshes.size());
  EXPECT_EQ(box.triangle_count(), xml.triangle_count());
  for (size_t i = 0; i < box.meshes.size(); ++i) {
    const TriangleMesh &a = box.meshes[i], &b = xml.meshes[i];
    ASSERT_EQ(a.triangle_count(), b.triangle_count()) << a.name;
    for (size_t t = 0; t < a.indices.size(); ++t)  // same triangles, same corners, same order
      EXPECT_EQ(a.positions[a.indices[t]], b.positions[b.indices[t]]) << a.name << " corner " << t;
    EXPECT_EQ(a.normals.empty(), b.normals.empty());
    EXPECT_EQ(a.light, b.light);
    EXPECT_EQ(box.bsdfs[size_t(a.bsdf)]->to_string(), xml.bsdfs[size_t(b.bsdf)]->to_string()) << a.name;
  }
  ASSERT_EQ(box.lights.size(), xml.lights.size());
  EXPECT_EQ(box.lights[0]->kind(), xml.lights[0]->kind());
  EXPECT_EQ(box.lights[0]->power(), xml.lights[0]->power());
  LightSampleLi la = box.lights[0]->sample_li(Vec3(0.1f, 0.5f, 0.2f), Vec2(0.3f, 0.8f));
  LightSampleLi lb = xml.lights[0]->sample_li(Vec3(0.1f, 0.5f, 0.2f), Vec2(0.3f, 0.8f));
  EXPECT_EQ(la.p, lb.p);
  EXPECT_EQ(la.L, lb.L);
  EXPECT_EQ(la.pdf, lb.pdf);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(box.camera.world_from_camera.matrix().m[size_t(i)],
                                         xml.camera.world_from_camera.matrix().m[size_t(i)]);
  EXPECT_EQ(box.camera.fov_deg, xml.camera.fov_deg);
  EXPECT_EQ(box.camera.fov_axis, xml.camera.fov_axis);
  EXPECT_EQ(box.camera.near_clip, xml.camera.near_clip);
  EXPECT_EQ(box.camera.far_clip, xml.camera.far_clip);
  EXPECT_EQ(box.film.width, xml.film.width);
  EXPECT_EQ(box.film.height, xml.film.height);
  EXPECT_EQ(box.film.filter, xml.film.filter);
  EXPECT_EQ(box.film.filter_radius, xml.film.filter_radius);
  EXPECT_EQ(box.integrator.type, xml.integrator.type);
  EXPECT_EQ(box.integrator.params, xml.integrator.params);
  EXPECT_EQ(box.spp, 64);
  box.build();
  xml.build();
  for (Vec2 px : {Vec2(10.5f, 20.5f), Vec2(128.f, 200.f), Vec2(250.f, 3.f)}) {
    Ray ra = box.camera.generate_ray(px, Vec2(0.3f, 0.7f)), rb = xml.camera.generate_ray(px, Vec2(0.3f, 0.7f));
    SurfaceInteraction sa, sb;
    ASSERT_EQ(box.intersect(ra, sa), xml.intersect(rb, sb));
    EXPECT_EQ(sa.p, sb.p);
    EXPECT_EQ(sa.mesh, sb.mesh);
  }
}

TEST(MitsubaXmlScenes, SponzaDabrovic) {
  Scene s = load_mitsuba_xml(kShared + "/scenes/sponza-dabrovic/scene.xml");
  for (const std::string& w : s.warnings.list()) ADD_FAILURE() << "unexpected warning: " << w;
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.triangle_count(), 66447u);
  EXPECT_TRUE(s.meshes[0].normals.empty());  // face_normals
  EXPECT_EQ(kinds(s), (std::map<std::string, int>{{"TwoSided/Diffuse", 1}}));
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0]->kind(), LightKind::Constant);
  EXPECT_EQ(s.lights[1]->kind(), LightKind::Directional);
  expect_vec(s.camera.position(), Vec3(-11.f, 1.8f, 0.4f), 1e-5f);
  expect_vec(normalize(s.camera.world_from_camera.vector(Vec3(0, 0, 1))), normalize(Vec3(15.f, 3.4f, -1.f)), 1e-5f);
  EXPECT_FLOAT_EQ(s.camera.fov_deg, 65.f);
  EXPECT_EQ(s.camera.fov_axis, FovAxis::Y);
  EXPECT_EQ(s.film.width, 640);
  EXPECT_EQ(s.film.height, 360);
  EXPECT_EQ(s.spp, 64);
  EXPECT_EQ(s.integrator.params.at("max_depth"), "-1");
  // The bounding box README.md gives for the model.
  AABB b = s.meshes[0].bounds();
  expect_vec(b.lo, Vec3(-17.40f, -0.91f, -7.80f), 0.01f);
  expect_vec(b.hi, Vec3(17.42f, 15.65f, 7.80f), 0.01f);
}

TEST(MitsubaXmlScenes, VeachAjar) {
  Scene s = load_mitsuba_xml(kShared + "/scenes/veach-ajar/scene.xml");
  // 21 PLY shapes (130 592 unique triangles; two teapot meshes three times each) and the light
  // rectangle.
  EXPECT_EQ(s.meshes.size(), 22u);
  EXPECT_EQ(s.triangle_count(), 382690u);  // README.md's count of the world, light included
  ASSERT_EQ(s.lights.size(), 1u);
  const TriangleMesh& light = s.meshes[0];
  EXPECT_EQ(light.name, "Light");
  EXPECT_EQ(light.light, 0);
  // README.md: x in [-5.170, -3.709], y in [0.185, 2.828], z = -4.444, facing -z.
  AABB lb = light.bounds();
  expect_vec(lb.lo, Vec3(-5.170f, 0.185f, -4.444f), 2e-3f);
  expect_vec(lb.hi, Vec3(-3.709f, 2.828f, -4.444f), 2e-3f);
  for (const Vec3& n : light.normals) expect_vec(n, Vec3(0.f, 0.f, -1.f), 1e-5f);
  EXPECT_LT(light.face_normal(0).z, 0.f);
  std::map<std::string, int> k = kinds(s);
  EXPECT_EQ(k["TwoSided/RoughConductor"], 4);  // floor, door handle, hinges, pot 2
  EXPECT_EQ(k["Dielectric"], 1);
  EXPECT_EQ(k["TwoSided/Diffuse"] + k["TwoSided/RoughConductor"] + k["Dielectric"], int(s.bsdfs.size()));
  int floor_bsdf = -1;
  for (const TriangleMesh& m : s.meshes)
    if (m.name == "Floor") floor_bsdf = m.bsdf;
  ASSERT_GE(floor_bsdf, 0);
  EXPECT_NE(s.bsdfs[size_t(floor_bsdf)]->to_string().find("Checkerboard"), std::string::npos);
  expect_vec(s.camera.position(), Vec3(4.05402f, 1.61647f, -2.30652f), 1e-5f);
  expect_vec(normalize(s.camera.world_from_camera.vector(Vec3(0, 0, 1))), Vec3(-0.990015f, -0.032298f, -0.137213f),
             1e-4f);
  EXPECT_FLOAT_EQ(s.camera.fov_deg, 60.f);
  EXPECT_EQ(s.camera.fov_axis, FovAxis::X);
  EXPECT_EQ(s.film.width, 1280);
  EXPECT_EQ(s.film.height, 720);
  EXPECT_EQ(s.film.filter, FilterKind::Tent);
  EXPECT_EQ(s.spp, 64);
  EXPECT_EQ(s.integrator.type, "path");
  EXPECT_EQ(s.integrator.params.at("max_depth"), "13");
  for (const std::string& w : s.warnings.list()) ADD_FAILURE() << "unexpected warning: " << w;
}

TEST(MitsubaXmlScenes, DefinesOverrideDefaults) {
  LoadOptions opts;
  opts.defines = {{"resx", "640"}, {"resy", "360"}, {"spp", "16"}, {"max_depth", "5"}};
  Scene s = load_scene(kShared + "/scenes/veach-ajar/scene.xml", opts);  // through the dispatch
  EXPECT_EQ(s.film.width, 640);
  EXPECT_EQ(s.film.height, 360);
  EXPECT_EQ(s.spp, 16);
  EXPECT_EQ(s.integrator.params.at("max_depth"), "5");
}

TEST(MitsubaXmlScenes, ModernHall) {
  Scene s = load_mitsuba_xml(kShared + "/scenes/modern-hall/scene.xml");
  // 19 OBJ meshes, 5 disks of 64 triangles, 8 rectangles: README.md's derived-OBJ count.
  EXPECT_EQ(s.meshes.size(), 19u + 5u + 8u);
  EXPECT_EQ(s.triangle_count(), 31247u);
  EXPECT_EQ(s.lights.size(), 13u);
  // The glass's absorbing interior (albedo 0, sigma_t 0.5 0.2 0.4): a medium transition, not an
  // index-matched boundary.
  ASSERT_EQ(s.media.size(), 1u);
  MediumProperties glass = s.media[0]->at(Vec3(0.f));
  EXPECT_EQ(glass.sigma_s, RGB(0.f));
  EXPECT_EQ(glass.sigma_a, RGB(0.5f, 0.2f, 0.4f));
  int with_medium = 0;
  for (const TriangleMesh& m : s.meshes)
    if (m.medium_transition) {
      ++with_medium;
      EXPECT_EQ(m.interior, 0);
      EXPECT_EQ(m.exterior, -1);
      EXPECT_FALSE(m.index_matched);
    }
  EXPECT_EQ(with_medium, 1);
  for (const std::string& w : s.warnings.list()) ADD_FAILURE() << "unexpected warning: " << w;
  std::map<std::string, int> k = kinds(s);
  EXPECT_EQ(k["Dielectric"], 1);
  EXPECT_EQ(k["TwoSided/RoughPlastic"], 1);
  EXPECT_EQ(k["TwoSided/Principled"], 1);
  EXPECT_EQ(k["TwoSided/RoughConductor"], 2);
  EXPECT_EQ(k["TwoSided/Diffuse"], 3 + 13);  // walls, wallpaper, spot holders + one per light
  EXPECT_EQ(s.integrator.type, "volpath");
  EXPECT_EQ(s.integrator.params.at("max_depth"), "65");
  EXPECT_FLOAT_EQ(s.camera.fov_deg, 70.f);
  EXPECT_EQ(s.film.width, 1024);
  EXPECT_EQ(s.film.height, 1024);
  expect_vec(s.camera.position(), Vec3(6.91182f, 1.65163f, 2.55414f), 1e-5f);
  // Light facings from README.md: Mitsuba's normal is to_world applied to +z as a normal, also
  // where the matrix has a negative determinant; the winding agrees with it.
  int disks = 0, big = 0;
  for (const TriangleMesh& m : s.meshes) {
    if (m.light < 0) continue;
    Vec3 n = m.normals.at(0), c = centroid(m);
    EXPECT_GT(dot(normalize(m.face_normal(0)), n), 0.99f) << m.name;
    if (m.triangle_count() == 64) {
      ++disks;
      expect_vec(n, Vec3(0.f, -1.f, 0.f), 1e-4f);
      EXPECT_NEAR(c.y, 5.61f, 0.01f);
      EXPECT_NEAR(m.surface_area(), 0.0346f, 0.0005f);
    }
    if (std::abs(c.x + 6.58f) < 0.05f && std::abs(c.y - 9.93f) < 0.05f) {
      ++big;
      expect_vec(n, normalize(Vec3(0.f, -0.31f, -0.95f)), 0.01f);
      EXPECT_NEAR(m.surface_area(), 39.8f, 0.1f);
    }
    if (std::abs(c.x + 1.43f) < 0.05f && std::abs(c.y + 2.86f) < 0.05f) {
      ++big;
      expect_vec(n, Vec3(0.f, 1.f, 0.f), 1e-3f);
    }
  }
  EXPECT_EQ(disks, 5);
  EXPECT_EQ(big, 2);
  s.build();
}
