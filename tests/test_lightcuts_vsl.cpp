// Lightcuts over virtual spherical lights (§5.4 with §6.2): the sphere bounds of
// lightcut_bounds.h against sampled VSL values, and Lightcuts at threshold -> 0 against brute
// force with the VSL kernel.
#include <gtest/gtest.h>

#include <cstdio>

#include "integrators/many_light.h"
#include "lightcuts_test_util.h"
#include "render/render_loop.h"
#include "manylight/evaluate/brute_force.h"
#include "manylight/evaluate/lightcut_bounds.h"
#include "manylight/evaluate/lightcuts.h"
#include "manylight/evaluate/stochastic_lightcuts.h"
#include "manylight/kernel/vsl.h"
#include "manylight/stages.h"

using namespace ml;
using namespace lightcuts_test;

namespace {

// Radii of every size against the scene (a 2-unit box): tiny spheres, small ones, and spheres
// the receivers sit inside; the VSLs' nodes also hold the area light's point VPLs.
std::vector<float> give_radii(const VPLSet& set, uint64_t seed) {
  PCG32 rng(seed, 1);
  std::vector<float> radii(set.size(), 0.f);
  for (size_t j = 0; j < set.size(); ++j) {
    if (set.vpls[j].type() != VPLType::Surface) continue;
    float u = rng.next_float();
    radii[j] = u < 0.1f ? 1e-4f : 0.6f * u * u;
  }
  return radii;
}

std::vector<std::vector<uint32_t>> vpls_below(const LightTree& t) {
  std::vector<std::vector<uint32_t>> below(t.node_count());
  for (uint32_t i = uint32_t(t.node_count()); i-- > 0;) {
    if (t.is_leaf(i)) {
      below[i] = {t.rep(i)};
    } else {
      below[i] = below[t.left(i)];
      below[i].insert(below[i].end(), below[t.right(i)].begin(), below[t.right(i)].end());
    }
  }
  return below;
}

}  // namespace

TEST(LightcutsVsl, SphereSolidAngleBoundIsExactForOneSphereAndOneOverD2ForPoints) {
  EXPECT_FLOAT_EQ(sphere_solid_angle_bound(4.f, 0.f, 0.f), 0.25f);
  for (float r : {0.01f, 0.3f, 1.f}) {
    for (float d : {0.5f, 1.f, 2.f, 10.f}) {
      double omega = d > r ? 2.0 * kPi * (1.0 - std::sqrt(1.0 - double(r) * r / (double(d) * d))) : 2.0 * kPi;
      double truth = omega / (kPi * double(r) * r);
      float b = sphere_solid_angle_bound(d * d, r, r);
      EXPECT_GE(double(b) * (1 + 1e-5), truth) << "r " << r << " d " << d;
      EXPECT_LE(double(b), truth * 1.001 + (d <= r ? 2.0 / (double(d) * d) : 0.0)) << "r " << r << " d " << d;
    }
  }
}

TEST(LightcutsVsl, ClusterBoundsHoldForSpheres) {
  // Every node of the trees, receivers on Lambertian, Phong and rough-metal surfaces: the sum
  // of the VSL kernel's values (visibility 1) over the node's lights against its bound.
  Scene s = mixed_scene(8);
  VPLSet set = make_vpls(s, 300, 31);
  VSLOptions o;
  o.samples = 16;
  VSLKernel vsl(o);
  vsl.set_radii(give_radii(set, 5));
  vsl.prepare(s, set);
  LightTree t;
  t.build(s, set, 3, vsl.bounds().radii);
  ASSERT_GT(t.radius_max(t.root(LightTreeKind::Oriented)), 0.3f);
  std::vector<std::vector<uint32_t>> below = vpls_below(t);
  std::vector<Receiver> receivers = camera_receivers(s);
  ASSERT_GT(receivers.size(), 40u);
  size_t checks = 0, inside = 0;
  double worst = 0;
  for (const Receiver& r : receivers) {
    const ReceiverBounds rb = make_receiver_bounds(r, vsl);
    ASSERT_TRUE(rb.spheres);
    for (uint32_t i = 0; i < t.node_count(); ++i) {
      double sum = 0;
      for (uint32_t j : below[i]) {
        sum += vsl.eval_index(s, r, set, j).value.luminance();
        const VPL& v = set.vpls[j];
        if (t.is_leaf(i) && v.type() == VPLType::Surface && length(v.p - r.si.p) < vsl.radii()[j]) ++inside;
      }
      const double bound = cluster_bound(rb, t, i);
      EXPECT_LE(sum, bound * (1.0 + 1e-4) + 1e-12) << "node " << i << " kind " << to_string(t.kind(i));
      if (bound > 0 && std::isfinite(bound)) worst = std::max(worst, sum / bound);
      // Stochastic Lightcuts' importance may only be zero where nothing arrives.
      if (sum > 0) {
        EXPECT_GT(cluster_importance(rb, t, i), 0.f) << "node " << i;
      }
      ++checks;
    }
  }
  std::printf("[ vsl bounds ] %zu cluster checks, %zu receiver-inside-sphere pairs, largest true/bound %.4f\n", checks,
              inside, worst);
  EXPECT_GT(inside, 50u);  // distinct (receiver, sphere) pairs
  EXPECT_GT(worst, 0.2);  // not vacuous: leaves come close
}

TEST(LightcutsVsl, EqualsBruteForceAtZeroThreshold) {
  Scene s = mixed_scene(12);
  VPLSet set = make_vpls(s, 800, 9);
  VSLKernel vsl(VSLOptions{});
  vsl.set_radii(give_radii(set, 6));
  vsl.prepare(s, set);
  LightcutsOptions o;
  o.threshold = 1e-7f;
  o.max_cut = int(set.size());
  LightcutsEvaluator lc(o);
  lc.prepare(s, set, vsl.bounds());
  BruteForceEvaluator bf;
  EvalScratch scratch;
  ShadeCounts counts;
  size_t n = 0;
  double total = 0;
  for (const Receiver& r : camera_receivers(s)) {
    ShadeCounts bc;
    double a = lc.shade(s, r, set, vsl, scratch, counts).luminance();
    double b = bf.shade(s, r, set, vsl, scratch, bc).luminance();
    EXPECT_NEAR(a, b, 1e-4 * b + 1e-9);
    total += b;
    ++n;
  }
  EXPECT_GT(n, 50u);
  EXPECT_GT(total / double(n), 1e-3);
  // Without the kernel's radii the tree cannot bound spheres: refused, not wrong.
  VPLSet points = set;
  VSLKernel fixed([] { VSLOptions o; o.radius = 0.1f; return o; }());
  fixed.prepare(s, points);
  LightcutsEvaluator lc2(o);
  lc2.prepare(s, points);
  ShadeCounts c2;
  EXPECT_THROW(lc2.shade(s, camera_receivers(s).front(), points, fixed, scratch, c2), Error);
}

TEST(LightcutsVsl, LightcutsAndStochasticLightcutsRenderWithVslsThroughInstantRadiosity) {
  // The IR copies the kernel's density-rule radii into the VPLs, where the tree reads them;
  // at a tight threshold the image matches brute force with the same VSLs.
  Scene s = cornell(16);
  auto render = [&](const std::string& evaluator, const std::string& threshold) {
    ParamSet p;
    p.set("singularity", "vsl", "test");
    p.set("evaluator", evaluator, "test");
    p.set("vpls", "400", "test");
    if (!threshold.empty()) p.set("threshold", threshold, "test");
    std::unique_ptr<Integrator> integ = create_integrator("ir", p);
    EXPECT_TRUE(p.unused().empty());
    RenderOptions opt;
    opt.spp = integ->total_spp(1, false);
    opt.seed = 3;
    RenderStats st;
    Image img = render_scene(s, *integ, opt, st).image;
    double sum = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) sum += img.at(x, y).luminance();
    return sum / double(img.width * img.height);
  };
  double mb = render("brute", ""), ml = render("lightcuts", "0.0001"), ms = render("stochastic", "");
  std::printf("[ vsl through ir ] mean brute %.5f, lightcuts %.5f, stochastic %.5f\n", mb, ml, ms);
  ASSERT_GT(mb, 0.01);
  EXPECT_NEAR(ml, mb, 0.005 * mb);
  EXPECT_NEAR(ms, mb, 0.1 * mb);
}

TEST(LightcutsVsl, TheVslKernelHandsItsDensityRadiiToTheLightTree) {
  // The kernel row `vsl` answers for its own radii (KernelBounds); the VPL records hold none.
  Scene s = cornell(8);
  VPLSet set = make_vpls(s, 500, 2);
  ParamSet p;
  std::unique_ptr<VPLKernel> k = find_stage_row(kernel_table(), "kernel", "vsl", "test").create(p);
  EXPECT_TRUE(k->bounds().spheres);
  k->prepare(s, set);
  const KernelBounds kb = k->bounds();
  ASSERT_EQ(kb.radii.size(), set.size());
  size_t spheres = 0;
  for (size_t j = 0; j < set.size(); ++j) spheres += kb.radii[j] > 0.f;
  EXPECT_GT(spheres, set.size() / 2);
  LightTree t;
  t.build(s, set, 1, kb.radii);
  EXPECT_GT(t.radius_max(t.root(LightTreeKind::Oriented)), 0.f);
  LightTree points;
  points.build(s, set, 1);
  EXPECT_EQ(points.radius_max(points.root(LightTreeKind::Oriented)), 0.f);
  // The point kernel has no radii and bounds by its G bound.
  std::unique_ptr<VPLKernel> pk = find_stage_row(kernel_table(), "kernel", "point", "test").create(p);
  pk->prepare(s, set);
  EXPECT_FALSE(pk->bounds().spheres);
  EXPECT_TRUE(pk->bounds().radii.empty());
}
