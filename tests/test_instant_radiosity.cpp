// Instant radiosity: Eq. 8 in closed form for one VPL, convergence of unbounded IR to the
// Cycles reference, where bounding removes energy (§5), generation invariants.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/image.h"
#include "image_test_util.h"
#include "integrators/many_light.h"
#include "io/loaders.h"
#include "manylight/evaluate/brute_force.h"
#include "manylight/generate/random_walk.h"
#include "manylight/kernel/point_vpl.h"
#include "render/render_loop.h"
#include "scene/bsdfs.h"
#include "scene/lights.h"

using namespace ml;

namespace {

const std::string kRefDir = std::string(MANYLIGHT_SHARED_DIR) + "/references/cornell-box/";

Scene small_box(int size) {
  Scene s = load_scene(kRefDir + "scene.xml");
  s.film.width = s.film.height = size;
  s.build();
  return s;
}

Image render_ir(const Scene& s, ParamSet p, int spp_request, uint64_t seed, RenderStats& stats) {
  ManyLightIntegrator ir(p);
  RenderOptions opt;
  opt.spp = ir.total_spp(spp_request, false);
  opt.seed = seed;
  return render_scene(s, ir, opt, stats).image;
}

}  // namespace

TEST(InstantRadiosity, OneVplMatchesClosedFormOfEq8) {
  // A diffuse floor (albedo 0.5) at y = 0 and one surface VPL of flux Φ at height h on a
  // diffuse ceiling (albedo 0.8) facing down. Eq. 8: Φ f_y G f_x with f = albedo/pi.
  Scene s;
  TriangleMesh floor;
  floor.name = "floor";
  floor.positions = {Vec3(-10, 0, -10), Vec3(10, 0, -10), Vec3(10, 0, 10), Vec3(-10, 0, 10)};
  floor.indices = {0, 2, 1, 0, 3, 2};  // normal +y
  floor.bsdf = 0;
  s.meshes.push_back(floor);
  s.bsdfs.push_back(make_diffuse(constant_texture(RGB(0.5f))));
  s.bsdfs.push_back(make_diffuse(constant_texture(RGB(0.8f))));
  s.film.width = s.film.height = 4;
  s.camera.world_from_camera = Transform::lookat(Vec3(0, 5, 0.01f), Vec3(0, 0, 0), Vec3(0, 1, 0));
  s.build();

  const float h = 2.f, dx = 1.5f;
  VPLSet set;
  VPL v;
  v.p = Vec3(dx, h, 0);
  v.n_oct = encode_octahedral(Vec3(0, -1, 0));
  // The stored incident direction points to where the light came from; the VPL surface
  // faces down, so it must point down for the one-sided BSDF.
  v.wi_oct = encode_octahedral(normalize(Vec3(0.3f, -1.f, 0.2f)));
  v.flux = RGB(2.f, 1.f, 0.5f);
  v.set_index_type(1, VPLType::Surface);
  v.depth = 1;
  set.vpls.push_back(v);

  SurfaceInteraction si;
  Ray down{Vec3(0, 1, 0), Vec3(0, -1, 0)};
  ASSERT_TRUE(s.intersect(down, si));
  Receiver r{si, si.to_local(Vec3(0, 1, 0)), BSDFContext{si.uv, TransportMode::Radiance}};
  EvalScratch scratch;
  ShadeCounts counts;
  BruteForceEvaluator bf;
  PointVPLKernel unbounded(kInfinity, kInfinity);
  RGB got = bf.shade(s, r, set, unbounded, scratch, counts);
  float d2 = dx * dx + h * h, cos_x = h / std::sqrt(d2), cos_y = cos_x;
  float G = cos_x * cos_y / d2;
  RGB expected = RGB(2.f, 1.f, 0.5f) * (0.8f * kInvPi) * (0.5f * kInvPi) * G;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], expected[c], 1e-4f * expected[c]) << c;
  EXPECT_EQ(counts.shadow_rays, 1u);
  // With a bound below G the geometry term is exactly b (§5, G_b = min(G, b)).
  PointVPLKernel bounded(0.5f * G, kInfinity);
  ShadeCounts c2;
  RGB b = bf.shade(s, r, set, bounded, scratch, c2);
  EXPECT_NEAR(b.r, 0.5f * expected.r, 1e-4f * expected.r);
  EXPECT_NEAR(c2.unbounded_luminance, expected.luminance(), 1e-4 * expected.luminance());
  // An occluder between them removes it.
  TriangleMesh wall;
  wall.name = "occluder";
  wall.positions = {Vec3(0.75f, 0.5f, -1), Vec3(0.75f, 0.5f, 1), Vec3(0.75f, 1.5f, 0)};
  wall.indices = {0, 1, 2};
  wall.bsdf = 0;
  s.meshes.push_back(wall);
  s.build();
  ASSERT_TRUE(s.intersect(down, si));
  r.si = si;
  EXPECT_TRUE(bf.shade(s, r, set, unbounded, scratch, counts).is_black());
}

TEST(InstantRadiosity, GenerationNormalisesByPathsAndIsDeterministic) {
  Scene s = small_box(8);
  RandomWalkOptions o;
  o.target_vpls = 3000;
  o.seed = 5;
  uint64_t rays = 0;
  VPLSet a = generate_random_walk_vpls(s, o, rays);
  EXPECT_GE(a.size(), 3000u);
  EXPECT_LT(a.size(), 3000u + 64u);  // cut at the first path boundary past the target
  EXPECT_GT(rays, 0u);
  EXPECT_GT(a.light_paths, 0u);
  for (const VPL& v : a.vpls) {
    EXPECT_EQ(v.type(), VPLType::Surface);  // direct light by NEE: no emitter vertices
    EXPECT_GE(v.depth, 1u);
    EXPECT_TRUE(v.flux.is_finite());
  }
  // Eq. 6: a cosine-sampled emission from the single area light carries exactly its power, so
  // every first-bounce VPL holds power / paths (the front of the box is open: some paths miss).
  double power = s.lights[0]->power().luminance();
  int first = 0;
  for (const VPL& v : a.vpls)
    if (v.depth == 1) {
      EXPECT_NEAR(v.flux.luminance(), power / double(a.light_paths), 1e-4 * power / double(a.light_paths));
      ++first;
    }
  EXPECT_GT(first, int(a.light_paths) / 2);
  EXPECT_LE(first, int(a.light_paths));
  uint64_t r2 = 0;
  VPLSet b = generate_random_walk_vpls(s, o, r2);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a.vpls[i].p, b.vpls[i].p);
  // max_depth 3 keeps only first-bounce VPLs (vertex 1 + 2 segments = 3).
  o.max_depth = 3;
  VPLSet c = generate_random_walk_vpls(s, o, r2);
  for (const VPL& v : c.vpls) EXPECT_EQ(v.depth, 1u);
}

TEST(InstantRadiosity, UnboundedConvergesToTheCyclesReference) {
  // 16x16 pixels, each the box mean of 16x16 reference pixels: exact comparison.
  Image ref = test::box_downsample(read_image(kRefDir + "reference.exr"), 16);
  Scene s = small_box(16);
  double err[3];
  const int passes[3] = {4, 16, 64};
  Image last;
  for (int i = 0; i < 3; ++i) {
    ParamSet p;
    p.set("vpls", "256", "test");
    p.set("passes", std::to_string(passes[i]), "test");
    RenderStats st;
    last = render_ir(s, p, 1, 11, st);
    err[i] = compare_images(last, ref).rel_mse;
  }
  // Unbiased: error falls roughly as 1/passes (x16 passes -> well below a third).
  EXPECT_LT(err[2], err[0] * 0.35) << err[0] << " " << err[1] << " " << err[2];
  EXPECT_LT(err[2], 5e-3) << err[2];
  RGB m = test::masked_mean(last, ref, 0.8f), mr = test::masked_mean(ref, ref, 0.8f);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[c] / mr[c], 1.0, 0.03) << c;
}

TEST(InstantRadiosity, BoundingDarkensCornersNotOpenWalls) {
  // §5, Fig. 10: G_b = min(G, b) loses energy where VPLs are close to the receiver: in the
  // corners and along the edges where walls meet.
  Scene s = small_box(32);
  auto render = [&](const char* clamp) {
    ParamSet p;
    p.set("vpls", "2000", "test");
    p.set("clamp", clamp, "test");
    RenderStats st;
    Image img = render_ir(s, p, 1, 3, st);
    return std::make_pair(img, st.values["bounding_removed_fraction"]);
  };
  auto [unb, f0] = render("none");
  auto [bnd, f1] = render("5");
  EXPECT_EQ(f0, 0.0);
  EXPECT_GT(f1, 0.01);
  EXPECT_LT(f1, 0.5);
  // Same VPLs and camera samples: the bound only ever removes light.
  double near_sum = 0, far_sum = 0;
  int near_n = 0, far_n = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      float lu = unb.at(x, y).luminance(), lb = bnd.at(x, y).luminance();
      EXPECT_LE(lb, lu * (1 + 1e-5f) + 1e-6f) << x << "," << y;
      Ray ray = s.camera.generate_ray(Vec2(x + 0.5f, y + 0.5f), Vec2(0.5f, 0.5f));
      SurfaceInteraction si;
      if (!s.intersect(ray, si) || si.light >= 0 || lu <= 0) continue;
      // Distance to the nearest edge of the box where two walls meet.
      float dx = 1.f - std::abs(si.p.x), dyl = si.p.y, dyh = 2.f - si.p.y, dz = si.p.z + 1.f;
      float walls[4] = {dx, dyl, dyh, dz};
      std::sort(walls, walls + 4);
      float edge = walls[1];  // the second-closest wall: both must be near for an edge
      float removed = 1.f - lb / lu;
      if (edge < 0.12f) {
        near_sum += removed;
        ++near_n;
      } else if (edge > 0.5f) {
        far_sum += removed;
        ++far_n;
      }
    }
  ASSERT_GT(near_n, 10);
  ASSERT_GT(far_n, 10);
  EXPECT_GT(near_sum / near_n, 3 * far_sum / far_n) << near_sum / near_n << " vs " << far_sum / far_n;
}

TEST(InstantRadiosity, DirectAsVplsAgreesWithNee) {
  // Direct light through oriented VPLs (the form Lightcuts needs) converges to the same image.
  Image ref = test::box_downsample(read_image(kRefDir + "reference.exr"), 16);
  Scene s = small_box(16);
  ParamSet p;
  p.set("vpls", "512", "test");
  p.set("passes", "32", "test");
  p.set("direct", "vpl", "test");
  RenderStats st;
  Image img = render_ir(s, p, 1, 2, st);
  RGB m = test::masked_mean(img, ref, 0.8f), mr = test::masked_mean(ref, ref, 0.8f);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[c] / mr[c], 1.0, 0.04) << c;
}

TEST(InstantRadiosity, BadParametersAreErrors) {
  auto make = [](const char* k, const char* v) {
    ParamSet p;
    p.set(k, v, "test");
    return ManyLightIntegrator(p);
  };
  EXPECT_THROW(make("vpls", "0"), Error);
  EXPECT_THROW(make("passes", "0"), Error);
  EXPECT_THROW(make("clamp", "-1"), Error);
  EXPECT_THROW(make("clamp", "abc"), Error);
  EXPECT_THROW(make("direct", "sometimes"), Error);
  EXPECT_THROW(make("clamping", "2"), Error);
}

TEST(InstantRadiosity, LightPathsDoNotLeakIntoAClosedGlossySphere) {
  // CornellBox-Glossy's sphere is a closed, smooth-shaded mesh with Phong kd + ks = 1.36 (it
  // reflects more than it receives). Directions above the shading normal but below the true
  // surface used to carry light paths inside it, where they bounced 40+ times gaining energy:
  // VPL fluxes 1600x the mean and IR images with pixels of 10^4. Such paths now stop.
  Scene s = load_scene(std::string(MANYLIGHT_SHARED_DIR) + "/scenes/cornell-box-mcguire/CornellBox-Glossy.obj");
  s.build();
  RandomWalkOptions o;
  o.target_vpls = 20000;
  o.seed = 3;
  uint64_t rays = 0;
  VPLSet set = generate_random_walk_vpls(s, o, rays);
  double sum = 0, peak = 0;
  uint32_t deepest = 0;
  for (const VPL& v : set.vpls) {
    sum += v.flux.max_component();
    peak = std::max(peak, double(v.flux.max_component()));
    deepest = std::max(deepest, v.depth);
  }
  const double mean = sum / double(set.size());
  std::printf("[ glossy sphere ] %zu VPLs: peak flux / mean %.1f, deepest vertex %u\n", set.size(), peak / mean, deepest);
  EXPECT_LT(peak / mean, 50.0);
  EXPECT_LT(deepest, 30u);
}
