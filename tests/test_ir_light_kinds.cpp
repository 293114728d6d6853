// Instant radiosity against the path tracer for every light kind of the core (area, point,
// spot, directional, constant, envmap) and with a glossy floor: random-walk VPLs start on
// every kind (§4.1), and both ways of handling direct light agree with the path tracer.
#include <gtest/gtest.h>

#include <functional>

#include "integrators/many_light.h"
#include "integrators/path_tracer.h"
#include "render/render_loop.h"
#include "scene/bsdfs.h"
#include "scene/lights.h"

using namespace ml;

namespace {

TriangleMesh quad(const std::string& name, Vec3 o, Vec3 u, Vec3 v, int bsdf) {
  TriangleMesh m;
  m.name = name;
  m.positions = {o, o + u, o + u + v, o + v};
  m.indices = {0, 1, 2, 0, 2, 3};  // normal along cross(u, v)
  m.bsdf = bsdf;
  return m;
}

// A floor, a back wall and a side wall (open elsewhere, so infinite lights reach in).
Scene open_corner(bool glossy_floor, const std::function<void(Scene&)>& add_light) {
  Scene s;
  s.source = "open corner";
  s.bsdfs.push_back(make_twosided(make_diffuse(constant_texture(RGB(0.6f, 0.5f, 0.4f)))));
  s.bsdfs.push_back(make_twosided(make_diffuse(constant_texture(RGB(0.3f, 0.6f, 0.3f)))));
  s.bsdfs.push_back(make_twosided(make_phong(constant_texture(RGB(0.3f)), constant_texture(RGB(0.4f)), 12.f)));
  s.meshes.push_back(quad("floor", Vec3(-2, 0, 2), Vec3(4, 0, 0), Vec3(0, 0, -4), glossy_floor ? 2 : 0));
  s.meshes.push_back(quad("back", Vec3(-2, 0, -2), Vec3(4, 0, 0), Vec3(0, 3, 0), 0));
  s.meshes.push_back(quad("side", Vec3(-2, 0, 2), Vec3(0, 0, -4), Vec3(0, 3, 0), 1));
  add_light(s);
  s.film.width = s.film.height = 12;
  s.camera.world_from_camera = Transform::lookat(Vec3(1.5f, 1.8f, 5.f), Vec3(-0.5f, 0.6f, -1.f), Vec3(0, 1, 0));
  s.camera.fov_deg = 50;
  s.build();
  return s;
}

RGB mean_of(const Scene& s, Integrator& integ, int spp, uint64_t seed) {
  RenderOptions opt;
  opt.spp = integ.total_spp(spp, true);
  opt.seed = seed;
  RenderStats st;
  return render_scene(s, integ, opt, st).image.mean();
}

void expect_ir_matches_path(const Scene& s, const char* what) {
  ParamSet pp;
  PathTracer pt(pp);
  RGB ref = mean_of(s, pt, 1024, 1);
  for (const char* direct : {"nee", "vpl"}) {
    ParamSet p;
    p.set("vpls", "300", "test");
    p.set("passes", "96", "test");
    p.set("direct", direct, "test");
    ManyLightIntegrator ir(p);
    RGB m = mean_of(s, ir, 1, 2);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(m[c] / ref[c], 1.0, 0.05) << what << ", direct=" << direct << ", channel " << c << ": ir " << m[c]
                                           << " path " << ref[c];
  }
}

}  // namespace

TEST(IrLightKinds, AreaLight) {
  expect_ir_matches_path(open_corner(false, [](Scene& s) {
    TriangleMesh l = quad("lamp", Vec3(-0.3f, 2.5f, -0.3f), Vec3(0, 0, 0.6f), Vec3(0.6f, 0, 0), 0);  // faces -y
    l.light = int(s.lights.size());
    s.lights.push_back(make_area_light(l, RGB(8.f)));
    s.meshes.push_back(l);
  }), "area");
}

TEST(IrLightKinds, PointLight) {
  expect_ir_matches_path(open_corner(false, [](Scene& s) { s.lights.push_back(make_point_light(Vec3(0.3f, 2.f, 0.f), RGB(6.f))); }),
                         "point");
}

TEST(IrLightKinds, SpotLight) {
  expect_ir_matches_path(open_corner(false, [](Scene& s) {
    s.lights.push_back(make_spot_light(Transform::lookat(Vec3(0, 2.6f, 0.5f), Vec3(-0.5f, 0, -0.5f), Vec3(0, 0, 1)), RGB(20.f),
                                       30.f, 20.f));
  }), "spot");
}

TEST(IrLightKinds, DirectionalLight) {
  expect_ir_matches_path(open_corner(false, [](Scene& s) {
    s.lights.push_back(make_directional_light(normalize(Vec3(-0.4f, -1.f, -0.5f)), RGB(2.f)));
  }), "directional");
}

TEST(IrLightKinds, ConstantEnvironment) {
  expect_ir_matches_path(open_corner(false, [](Scene& s) { s.lights.push_back(make_constant_light(RGB(0.8f))); }),
                         "constant");
}

TEST(IrLightKinds, EnvironmentMap) {
  expect_ir_matches_path(open_corner(false, [](Scene& s) {
    std::vector<RGB> texels(16 * 8, RGB(0.2f, 0.25f, 0.3f));
    for (int x = 5; x < 8; ++x) texels[2 * 16 + x] = RGB(20.f, 18.f, 12.f);  // a bright patch high up
    s.lights.push_back(make_envmap_light(16, 8, texels, 1.f, Transform()));
  }), "envmap");
}

TEST(IrLightKinds, GlossyFloorVplsUseTheirBsdf) {
  // A Phong floor: VPLs on it reflect toward each receiver by the BSDF and the stored
  // incident direction, not as Lambertian emitters; IR agrees with the path tracer.
  expect_ir_matches_path(open_corner(true, [](Scene& s) { s.lights.push_back(make_point_light(Vec3(0.3f, 2.f, 0.f), RGB(6.f))); }),
                         "glossy floor");
}
