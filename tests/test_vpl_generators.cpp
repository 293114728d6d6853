// The VPL generators of §4.2 (rejection, camera VPLs, Metropolis): each must be unbiased with
// respect to the VPL estimator it feeds (no bound: the mean over seeds converges to the path
// tracer's image), on a view that sees a small part of the Cornell box, so that most light
// paths miss what the camera sees; and each must put more of its VPL flux where the camera looks.
#include <gtest/gtest.h>

#include <cmath>

#include "core/parallel.h"
#include <map>
#include <string>

#include "core/image.h"
#include "generator_test_util.h"
#include "integrators/many_light.h"
#include "integrators/path_tracer.h"
#include "io/loaders.h"
#include "manylight/generate/camera_vpls.h"
#include "manylight/generate/pilot.h"
#include "manylight/generate/random_walk.h"
#include "manylight/generate/rejection.h"
#include "render/render_loop.h"

using namespace ml;

using test::expect_unbiased;
using test::narrow_view;

TEST(PilotReceivers, CoverTheFilmAndSeeTheScene) {
  const Scene s = narrow_view(16);
  uint64_t rays = 0;
  auto receivers = trace_pilot_receivers(s, 64, 3, -1, rays);
  EXPECT_EQ(receivers.size(), 64u);  // the narrow view sees walls everywhere
  EXPECT_EQ(rays, 64u);
  double w = 0;
  for (const PilotReceiver& r : receivers) w += r.weight;
  EXPECT_NEAR(w, 1.0, 1e-5);
}

TEST(RejectionGenerator, UnbiasedAgainstThePathTracer) { expect_unbiased("rejection", 400, 8, 6); }

TEST(RejectionGenerator, KeepsVplsTheCameraSeesAndCountsThem) {
  // Most random-walk VPLs light the narrow view's patch little: the kept set has more of its
  // flux where the pilot receivers are, and the statistics say what was done.
  const Scene s = narrow_view(16);
  RejectionOptions o;
  o.target_vpls = 2000;
  GenerateContext ctx;
  ctx.seed = 9;
  uint64_t rays = 0;
  RejectionStats st;
  VPLSet kept = generate_rejection_vpls(s, o, ctx, rays, st);
  EXPECT_GE(kept.size(), 2000u);
  EXPECT_EQ(st.accepted, kept.size());
  EXPECT_GT(st.candidates, st.accepted + st.accepted / 4);  // a real share rejected
  EXPECT_GT(st.pilot_seconds, 0.0);
  EXPECT_GT(st.average_contribution, 0.0);
  RandomWalkOptions w;
  w.target_vpls = 2000;
  w.seed = 9;
  VPLSet walk = generate_random_walk_vpls(s, w, rays);
  uint64_t r2 = 0;
  auto receivers = trace_pilot_receivers(s, 256, 77, -1, r2);
  auto seen_share = [&](const VPLSet& set) {  // the mean image contribution per unit of flux
    double c = 0;
    for (const VPL& v : set.vpls) c += pilot_contribution(s, receivers, v, r2) / v.flux.luminance();
    return c / double(set.size());
  };
  EXPECT_GT(seen_share(kept), 1.3 * seen_share(walk));
}

TEST(RejectionGenerator, BadParametersAreErrors) {
  for (const auto& [k, v] : std::vector<std::pair<std::string, std::string>>{
           {"epsilon", "0"}, {"epsilon", "2"}, {"pilot", "0"}, {"pilot_vpls", "-1"}, {"vpls", "0"},
           {"pilot_clamping", "-0.1"}, {"pilot_clamping", "nan"}}) {
    ParamSet p;
    p.set("generator", "rejection", "test");
    p.set(k, v, "test");
    EXPECT_THROW(ManyLightIntegrator{p}, Error) << k << "=" << v;
  }
}

TEST(CameraGenerator, UnbiasedAgainstThePathTracer) {
  expect_unbiased("camera", 300, 8, 6, {{"camera", "200"}});
}

TEST(CameraGenerator, MakesFirstBounceVplsWhereTheCameraLooks) {
  const Scene s = narrow_view(16);
  CameraVPLOptions o;
  o.light_vpls = 500;
  o.camera_paths = 400;
  GenerateContext ctx;
  ctx.seed = 4;
  uint64_t rays = 0;
  CameraVPLStats st;
  VPLSet set = generate_camera_vpls(s, o, ctx, rays, st);
  EXPECT_EQ(st.camera_rays, uint64_t(pilot_camera_rays(s, 400)));
  EXPECT_GT(st.camera_vpls, 100u);  // diffuse walls: a sub-path makes one unless its light connection is blocked
  EXPECT_EQ(set.size(), st.light_vpls + st.camera_vpls);
  EXPECT_GT(st.density_rays, 0u);
  // The camera VPLs carry a real share of the first-bounce flux, and all fluxes are finite.
  EXPECT_GT(st.camera_flux_share, 0.1);
  EXPECT_LT(st.camera_flux_share, 0.95);
  for (const VPL& v : set.vpls) EXPECT_TRUE(v.flux.is_finite());
  // Deterministic, and the same for one thread and two.
  set_thread_count(1);
  VPLSet again = generate_camera_vpls(s, o, ctx, rays, st);
  set_thread_count(0);
  ASSERT_EQ(again.size(), set.size());
  for (size_t i = 0; i < set.size(); ++i) EXPECT_EQ(again.vpls[i].flux, set.vpls[i].flux) << i;
}

TEST(CameraGenerator, CameraOnlyFirstBounceIsUnbiasedAtMaxDepthThree) {
  // With max_depth 3 only first-bounce VPLs light the image: the MIS weights must sum to one
  // for every pair (y, z), else this is off. (Checks the weights apart from deeper VPLs.)
  expect_unbiased("camera", 300, 8, 6, {{"camera", "200"}, {"max_depth", "3"}});
}

TEST(GeneratorStatistics, ImageShareAndRateAreReportedAndRankTheGenerators) {
  // vpl_image_share (per VPL, image radiance per watt of its flux) is what rejection and
  // Metropolis raise: on the narrow view they must beat the random walk. (Camera VPLs light
  // the points their sub-paths start from, which in a closed box see most of the box anyway:
  // there the share cannot tell them apart; bench/RESULTS.md has the Veach Ajar.)
  const Scene s = narrow_view(16);
  std::map<std::string, double> share;
  for (const char* g : {"random-walk", "rejection", "metropolis", "camera"}) {
    RenderStats st;
    test::render_generator(s, g, 400, 1, 3, st);
    ASSERT_TRUE(st.values.count("vpl_image_share")) << g;
    EXPECT_GT(st.values["vpls_per_second"], 0.0) << g;
    share[g] = st.values["vpl_image_share"];
  }
  EXPECT_GT(share["random-walk"], 0.0);
  for (const char* g : {"rejection", "metropolis"}) EXPECT_GT(share[g], 1.2 * share["random-walk"]) << g;
  EXPECT_GT(share["camera"], 0.0);
}
