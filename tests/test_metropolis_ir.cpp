// Metropolis instant radiosity (generator `metropolis`, §4.2.2): unbiased with respect to the
// VPL estimator (no bound: the mean over seeds converges to the path tracer's image), also when
// the pilot sees little (the floor of the target carries the rest), deterministic and
// thread-count free, with sane statistics, and more of its VPL flux where the camera looks.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "core/error.h"
#include "core/image.h"
#include "core/parallel.h"
#include "generator_test_util.h"
#include "integrators/many_light.h"
#include "integrators/path_tracer.h"
#include "io/loaders.h"
#include "manylight/generate/metropolis.h"
#include "manylight/generate/pilot.h"
#include "manylight/generate/random_walk.h"
#include "render/render_loop.h"

using namespace ml;

namespace {

using test::Extra;
using test::narrow_view;

void expect_unbiased(int vpls, int passes, int seeds, const Extra& extra) {
  test::expect_unbiased("metropolis", vpls, passes, seeds, extra);
}

MetropolisOptions small_options() {
  MetropolisOptions o;
  o.target_vpls = 600;
  o.bootstrap_paths = 256;
  o.pilot_receivers = 64;
  return o;
}

}  // namespace

TEST(MetropolisGenerator, UnbiasedAgainstThePathTracer) {
  expect_unbiased(400, 8, 6, {{"bootstrap", "256"}, {"pilot", "64"}});
}

TEST(MetropolisGenerator, UnbiasedWithDirectLightAsVpls) {
  expect_unbiased(400, 8, 6, {{"bootstrap", "256"}, {"pilot", "64"}, {"direct", "vpl"}});
}

TEST(MetropolisGenerator, UnbiasedWhenThePilotSeesLittle) {
  // One receiver: almost all of the view is lit by states the floor of the target keeps
  // (noisier: more seeds; 64 seeds agree within 1.3% in every block).
  expect_unbiased(400, 8, 24, {{"bootstrap", "256"}, {"pilot", "1"}, {"floor", "0.2"}});
}

TEST(MetropolisGenerator, DeterministicAndFreeOfTheThreadCount) {
  const Scene s = narrow_view(16);
  const MetropolisOptions o = small_options();
  GenerateContext ctx;
  ctx.seed = 4;
  ctx.pass = 2;
  auto run = [&](int threads) {
    set_thread_count(threads);
    uint64_t rays = 0;
    MetropolisStats st;
    VPLSet set = generate_metropolis_vpls(s, o, ctx, rays, st);
    set_thread_count(0);
    return std::make_pair(set, rays);
  };
  const auto [one, rays1] = run(1);
  const auto [two, rays2] = run(2);
  const auto [again, rays3] = run(2);
  ASSERT_GT(one.size(), 0u);
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(0, std::memcmp(one.vpls.data(), two.vpls.data(), one.bytes()));
  ASSERT_EQ(two.size(), again.size());
  EXPECT_EQ(0, std::memcmp(two.vpls.data(), again.vpls.data(), two.bytes()));
  EXPECT_EQ(rays1, rays2);
  EXPECT_EQ(rays2, rays3);
  ctx.pass = 3;  // another pass, another set
  uint64_t rays = 0;
  MetropolisStats st;
  const VPLSet other = generate_metropolis_vpls(s, o, ctx, rays, st);
  EXPECT_FALSE(other.size() == one.size() && std::memcmp(other.vpls.data(), one.vpls.data(), one.bytes()) == 0);
}

TEST(MetropolisGenerator, StatisticsArePresentAndSane) {
  const Scene s = narrow_view(16);
  const MetropolisOptions o = small_options();
  GenerateContext ctx;
  ctx.seed = 7;
  uint64_t rays = 0;
  MetropolisStats st;
  const VPLSet set = generate_metropolis_vpls(s, o, ctx, rays, st);
  EXPECT_EQ(st.chains, uint64_t(o.chains));
  EXPECT_EQ(st.bootstrap_paths, uint64_t(o.bootstrap_paths));
  EXPECT_EQ(set.light_paths, uint64_t(o.bootstrap_paths));
  EXPECT_GT(st.normalisation, 0.0);
  EXPECT_GT(st.pilot_seconds, 0.0);
  EXPECT_EQ(st.records, set.size());  // direct light by NEE: no LightRef VPLs
  // About the target: states with their VPLs per path, repeats merged.
  EXPECT_GT(set.size(), o.target_vpls / 2);
  EXPECT_LT(set.size(), 2 * o.target_vpls);
  uint64_t proposed = 0;
  for (size_t k = 0; k < 3; ++k) {
    ASSERT_GT(st.proposed[k], 0u) << "mutation " << k;
    const double rate = double(st.accepted[k]) / double(st.proposed[k]);
    EXPECT_GT(rate, 0.0) << "mutation " << k;
    EXPECT_LT(rate, 1.0) << "mutation " << k;
    proposed += st.proposed[k];
  }
  EXPECT_EQ(proposed, st.states);
  // Small steps are accepted more often than independent ones.
  EXPECT_GT(st.accepted[kLightMutation] * st.proposed[kLargeStep], st.accepted[kLargeStep] * st.proposed[kLightMutation]);

  // The same figures in the render statistics, accumulated over passes.
  ParamSet p;
  p.set("generator", "metropolis", "test");
  p.set("vpls", "300", "test");
  p.set("bootstrap", "128", "test");
  p.set("pilot", "32", "test");
  p.set("passes", "2", "test");
  ManyLightIntegrator ir(p);
  RenderOptions opt;
  opt.spp = ir.total_spp(1, false);
  RenderStats rs;
  render_scene(narrow_view(8), ir, opt, rs);
  for (const char* key : {"metropolis_large_step_acceptance", "metropolis_light_acceptance",
                          "metropolis_connection_acceptance"}) {
    ASSERT_TRUE(rs.values.count(key)) << key;
    EXPECT_GT(rs.values[key], 0.0) << key;
    EXPECT_LT(rs.values[key], 1.0) << key;
  }
  EXPECT_EQ(rs.values["metropolis_chains"], 8.0);
  EXPECT_EQ(rs.values["metropolis_bootstrap_paths"], 256.0);
  EXPECT_GT(rs.values["metropolis_states"], 0.0);
}

TEST(MetropolisGenerator, MoreFluxWhereTheCameraLooks) {
  const Scene s = narrow_view(16);
  MetropolisOptions o = small_options();
  o.target_vpls = 2000;
  GenerateContext ctx;
  ctx.seed = 9;
  uint64_t rays = 0;
  MetropolisStats st;
  const VPLSet mir = generate_metropolis_vpls(s, o, ctx, rays, st);
  RandomWalkOptions w;
  w.target_vpls = 2000;
  w.seed = 9;
  const VPLSet walk = generate_random_walk_vpls(s, w, rays);
  uint64_t r2 = 0;
  const auto receivers = trace_pilot_receivers(s, 256, 77, -1, r2);  // not the generator's
  auto seen_share = [&](const VPLSet& set) {  // the mean image contribution per unit of flux
    double c = 0;
    for (const VPL& v : set.vpls) c += pilot_contribution(s, receivers, v, r2) / v.flux.luminance();
    return c / double(set.size());
  };
  EXPECT_GT(seen_share(mir), 1.5 * seen_share(walk));
}

TEST(MetropolisGenerator, BadParametersAreErrors) {
  for (const auto& [k, v] : Extra{{"large_step", "0"},
                                  {"large_step", "1.5"},
                                  {"connection", "-0.1"},
                                  {"connection", "1.1"},
                                  {"floor", "0"},
                                  {"floor", "2"},
                                  {"chains", "0"},
                                  {"bootstrap", "0"},
                                  {"pilot", "0"},
                                  {"vpls", "0"},
                                  {"rr_depth", "-1"}}) {
    ParamSet p;
    p.set("generator", "metropolis", "test");
    p.set(k, v, "test");
    EXPECT_THROW(ManyLightIntegrator{p}, Error) << k << "=" << v;
  }
  ParamSet ok;
  ok.set("generator", "metropolis", "test");
  ok.set("large_step", "1", "test");
  ok.set("connection", "0", "test");
  EXPECT_NO_THROW(ManyLightIntegrator{ok});
}
