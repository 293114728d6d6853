// Lightcuts (§6.2) and Stochastic Lightcuts: light-tree invariants, the representative pmf,
// every bound against sampled true values, Lightcuts = brute force at threshold -> 0, the 2%
// criterion against brute force, Stochastic Lightcuts converging to brute force, and the
// method wiring through instant radiosity. Reconstruction cuts: test_lightcuts_reconstruction.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "core/error.h"
#include "core/sampling.h"
#include "integrators/many_light.h"
#include "io/loaders.h"
#include "lightcuts_test_util.h"
#include "manylight/evaluate/brute_force.h"
#include "manylight/evaluate/lightcut_bounds.h"
#include "manylight/evaluate/lightcuts.h"
#include "manylight/evaluate/stochastic_lightcuts.h"
#include "manylight/generate/random_walk.h"
#include "manylight/kernel/point_vpl.h"
#include "render/render_loop.h"
#include "scene/bsdfs.h"
#include "scene/lights.h"
#include "scene/texture.h"

using namespace ml;

namespace {

using namespace lightcuts_test;

// Lights (VPL indices) below each node.
std::vector<std::vector<uint32_t>> leaves_below(const LightTree& t) {
  std::vector<std::vector<uint32_t>> out(t.node_count());
  std::function<void(uint32_t)> rec = [&](uint32_t i) {
    if (t.is_leaf(i)) {
      out[i] = {t.rep(i)};
      return;
    }
    rec(t.left(i));
    rec(t.right(i));
    out[i] = out[t.left(i)];
    out[i].insert(out[i].end(), out[t.right(i)].begin(), out[t.right(i)].end());
  };
  for (int k = 0; k < kLightTreeKinds; ++k)
    if (t.root(LightTreeKind(k)) != LightTree::kNone) rec(t.root(LightTreeKind(k)));
  return out;
}

float angle_between(const Vec3& a, const Vec3& b) { return std::acos(std::clamp(dot(a, b), -1.f, 1.f)); }

}  // namespace

TEST(LightTree, NodesBoundTheirChildrenAndLeavesAreAllLights) {
  Scene s = mixed_scene(4);
  VPLSet set = make_vpls(s, 2000, 3);
  LightTree t;
  t.build(s, set, 11);
  const LightTreeStats& st = t.stats();
  ASSERT_EQ(st.lights, set.size());
  for (int k = 0; k < kLightTreeKinds; ++k) EXPECT_GT(st.lights_per_kind[size_t(k)], 0u) << to_string(LightTreeKind(k));
  EXPECT_EQ(t.node_count(), 2 * set.size() - 3);  // three trees of m_k lights: sum(2 m_k - 1)
  std::printf("[ light tree ] %s\n", st.to_string().c_str());

  std::vector<int> seen(set.size(), 0);
  size_t leaves = 0;
  std::vector<std::vector<uint32_t>> below = leaves_below(t);
  for (uint32_t i = 0; i < t.node_count(); ++i) {
    EXPECT_EQ(t.subtree_end(i), i + 2 * below[i].size() - 1) << "node " << i;  // [i, end) is the subtree
    if (t.is_leaf(i)) {
      ++leaves;
      ++seen[t.rep(i)];
      TreeLight l = classify_vpl(s, set.vpls[t.rep(i)], t.rep(i));
      EXPECT_EQ(t.lo(i), l.p);
      EXPECT_EQ(t.hi(i), l.p);
      EXPECT_EQ(t.kind(i), l.kind);
      continue;
    }
    const uint32_t a = t.left(i), b = t.right(i);
    ASSERT_EQ(a, i + 1);
    ASSERT_EQ(b, i + 2 * below[a].size());  // the 2m - 1 layout
    EXPECT_EQ(t.kind(a), t.kind(i));
    EXPECT_EQ(t.kind(b), t.kind(i));
    for (uint32_t c : {a, b}) {
      for (int d = 0; d < 3; ++d) {
        EXPECT_LE(t.lo(i)[d], t.lo(c)[d]);
        EXPECT_GE(t.hi(i)[d], t.hi(c)[d]);
      }
      EXPECT_LE(t.min_depth(i), t.min_depth(c));
      if (t.kind(i) == LightTreeKind::Oriented && t.cos_half(i) > -1.f) {
        // The child's cone lies inside the parent's.
        float ti = std::acos(t.cos_half(i)), tc = std::acos(std::clamp(t.cos_half(c), -1.f, 1.f));
        EXPECT_LE(angle_between(t.axis(i), t.axis(c)) + tc, ti + 1e-3f) << "node " << i;
      }
    }
    EXPECT_TRUE(t.rep(i) == t.rep(a) || t.rep(i) == t.rep(b));
    EXPECT_EQ(t.weight(i), t.weight(a) + t.weight(b));
    RGB sum = t.intensity(a) + t.intensity(b);
    for (int ch = 0; ch < 3; ++ch) EXPECT_FLOAT_EQ(t.intensity(i)[ch], sum[ch]);
    // Every light below lies in the box and (oriented) its normal in the cone.
    for (uint32_t j : below[i]) {
      TreeLight l = classify_vpl(s, set.vpls[j], j);
      for (int d = 0; d < 3; ++d) {
        EXPECT_GE(l.p[d], t.lo(i)[d]);
        EXPECT_LE(l.p[d], t.hi(i)[d]);
      }
      if (t.kind(i) == LightTreeKind::Oriented) {
        EXPECT_GE(dot(l.n, t.axis(i)), t.cos_half(i) - 1e-5f) << "node " << i;
      }
    }
  }
  EXPECT_EQ(leaves, set.size());
  for (size_t j = 0; j < set.size(); ++j) EXPECT_EQ(seen[j], 1) << "VPL " << j;
}

TEST(LightTree, RepresentativePmfIsTheIntensityShare) {
  // 24 lights of very different intensities; the root's and one inner node's representative,
  // over 40000 seeds, against w_j / w_node: a chi-square test (23 dof, p > 0.001 each).
  std::vector<TreeLight> lights;
  PCG32 rng(1, 2);
  for (uint32_t j = 0; j < 24; ++j) {
    TreeLight l;
    l.p = Vec3(rng.next_float(), rng.next_float(), rng.next_float()) * 4.f;
    l.intensity = RGB(0.05f + rng.next_float()) * (j % 5 == 0 ? 8.f : 1.f);
    l.vpl = j;
    lights.push_back(l);
  }
  constexpr int kSeeds = 40000;
  LightTree t;
  t.build(lights, 0);
  const uint32_t inner = t.left(t.root(LightTreeKind::Omni));
  ASSERT_FALSE(t.is_leaf(inner));
  std::vector<double> root_count(24, 0), inner_count(24, 0);
  for (int seed = 0; seed < kSeeds; ++seed) {
    t.build(lights, uint64_t(seed));  // same topology (it does not depend on the seed)
    ++root_count[t.rep(t.root(LightTreeKind::Omni))];
    ++inner_count[t.rep(inner)];
  }
  std::vector<std::vector<uint32_t>> below = leaves_below(t);
  auto chi2 = [&](const std::vector<double>& count, uint32_t node) {
    double stat = 0;
    int cells = 0;
    for (uint32_t j : below[node]) {
      double expected = kSeeds * double(t.light_weight(j)) / double(t.weight(node));
      stat += (count[j] - expected) * (count[j] - expected) / expected;
      ++cells;
    }
    double outside = 0;
    for (uint32_t j = 0; j < 24; ++j) outside += count[j];
    EXPECT_EQ(outside, double(kSeeds));
    return std::pair<double, int>(stat, cells - 1);
  };
  auto [s_root, dof_root] = chi2(root_count, t.root(LightTreeKind::Omni));
  auto [s_inner, dof_inner] = chi2(inner_count, inner);
  // 0.999 quantiles: chi2(23) 49.7; inner nodes have fewer cells (smaller quantile).
  EXPECT_LT(s_root, 49.7) << dof_root << " dof";
  EXPECT_LT(s_inner, 49.7) << dof_inner << " dof";
  for (uint32_t j = 0; j < 24; ++j)
    if (std::find(below[inner].begin(), below[inner].end(), j) == below[inner].end()) {
      EXPECT_EQ(inner_count[j], 0);
    }
}

TEST(LightTree, BuildCostAndMemory) {
  Scene s = cornell(4);
  VPLSet set = make_vpls(s, 20000, 5);
  LightTree t;
  t.build(s, set, 1);
  const LightTreeStats& st = t.stats();
  std::printf("[ light tree ] %s\n", st.to_string().c_str());
  // Two nodes per light of 64 (Node) + 12 (intensity) + 4 (subtree end) bytes, and 4 for the
  // light's weight: 164 without radii or mirror cones.
  EXPECT_LT(st.bytes_per_light(), 165.0);
  EXPECT_GT(st.bytes_per_light(), 100.0);
  EXPECT_LT(st.build_seconds, 2.0);
  // Tree quality: the root of the oriented tree splits the box's lights somewhere sensible
  // (neither child holds almost everything).
  uint32_t root = t.root(LightTreeKind::Oriented);
  ASSERT_NE(root, LightTree::kNone);
  double m = double(t.right(root) - root) / 2.0;  // lights in the left subtree
  EXPECT_GT(m, 0.01 * double(st.lights_per_kind[1]));
  EXPECT_LT(m, 0.99 * double(st.lights_per_kind[1]));
}

TEST(LightcutsBounds, MaxCosToBoxNeverBelowSampledPoints) {
  PCG32 rng(7, 9);
  int checked = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    Vec3 axis = square_to_uniform_sphere(Vec2(rng.next_float(), rng.next_float()));
    Vec3 a(rng.next_float() * 4 - 2, rng.next_float() * 4 - 2, rng.next_float() * 4 - 2);
    Vec3 e(rng.next_float(), rng.next_float(), rng.next_float() * (trial % 3 == 0 ? 0.f : 1.f));
    Vec3 lo = a, hi = a + e;
    float bound = max_cos_to_box(axis, lo, hi);
    for (int k = 0; k < 50; ++k) {
      Vec3 v = lo + Vec3(rng.next_float() * e.x, rng.next_float() * e.y, rng.next_float() * e.z);
      if (length(v) < 1e-4f) continue;
      EXPECT_LE(dot(axis, normalize(v)), bound + 1e-5f) << "trial " << trial;
      ++checked;
    }
  }
  EXPECT_GT(checked, 90000);
}

namespace {

// What one run of check_bounds exercised.
struct BoundsReport {
  size_t lambertian = 0, glossy = 0, omni_cones = 0;
  size_t off_mirror = 0;  // (glossy receiver, node) pairs bounded off the receiver's mirror direction
  size_t below_peak = 0;  // pairs bounded below every off-mirror band and the peak (grazing, f_max cos)
  size_t half_vector = 0;  // pairs whose lobe the half-vector bands bounded below the off-mirror ones
  double worst = 0;       // largest true / bound seen
  size_t estimate_above_bound = 0;  // clusters whose estimate exceeds their bound on the true sum
  size_t error_above_bound = 0;     // ... and whose error does
};

// For every node of the three trees (3000 VPLs) and receivers at every other pixel of `s`: each light's
// true geometric and material terms, random points (and normals) inside the node's box (and
// cone), and the sum of the kernel's values over the node, with and without a bound on G,
// against the bounds (EXPECTs inside).
BoundsReport check_bounds(const Scene& s) {
  VPLSet set = make_vpls(s, 3000, 21);
  LightTree t;
  t.build(s, set, 2);
  std::vector<std::vector<uint32_t>> below = leaves_below(t);
  std::vector<TreeLight> lights(set.size());
  for (uint32_t j = 0; j < set.size(); ++j) lights[j] = classify_vpl(s, set.vpls[j], j);
  std::vector<Receiver> receivers = camera_receivers(s);
  EXPECT_GT(receivers.size(), 40u);
  PointVPLKernel unbounded(kInfinity, kInfinity), bounded(2.f, kInfinity);
  PCG32 rng(3, 4);
  size_t geo_checks = 0, mat_checks = 0, sum_checks = 0, finite = 0;
  BoundsReport rep;
  size_t &lambertian = rep.lambertian, &glossy = rep.glossy, &omni_cones = rep.omni_cones, &off_mirror = rep.off_mirror;
  double& worst = rep.worst;
  auto check = [&](double truth, double bound, const char* what, uint32_t node) {
    EXPECT_LE(truth, bound * (1.0 + 1e-5) + 1e-12) << what << " node " << node << " kind " << to_string(t.kind(node));
    if (bound > 0 && std::isfinite(bound)) worst = std::max(worst, truth / bound);
  };
  for (size_t ri = 0; ri < receivers.size(); ri += 2) {
    const Receiver& r = receivers[ri];
    const BSDF& bsdf = *r.si.bsdf;
    (bsdf.is_lambertian() ? lambertian : glossy)++;
    const Vec3 x = r.si.p;
    auto true_material = [&](const Vec3& wi_world) {
      Vec3 wl = r.si.to_local(wi_world);
      return double(bsdf.f(r.ctx, r.wo, wl).max_component() * std::abs(wl.z));
    };
    ReceiverBounds rb_unb = make_receiver_bounds(r, kInfinity), rb_b = make_receiver_bounds(r, 2.f);
    for (uint32_t i = 0; i < t.node_count(); ++i) {
      const LightTreeKind kind = t.kind(i);
      const float g = geometric_bound(t, i, x);
      const MaterialBound mb = material_bound(rb_unb, t, i);
      if (std::isfinite(g)) ++finite;
      if (mb.f_cos > 0.f && std::find(rb_unb.m_off.begin(), rb_unb.m_off.end(), mb.f_cos) != rb_unb.m_off.end() &&
          mb.f_cos < rb_unb.m)
        ++off_mirror;
      if (mb.f_cos > 0.f && mb.f_cos < rb_unb.m &&
          std::all_of(rb_unb.m_off.begin(), rb_unb.m_off.end(), [&](float m) { return mb.f_cos < m; }))
        ++rep.below_peak;
      if (!rb_unb.lambertian && mb.f_cos > 0.f) {
        // Without the half-vector bands (lobe_h at the peak) the same pair's bound is larger.
        ReceiverBounds no_half = rb_unb;
        no_half.lobe_h.fill(kInfinity);
        if (mb.f_cos < 0.9f * material_bound(no_half, t, i).f_cos) ++rep.half_vector;
      }
      for (uint32_t j : below[i]) {
        const TreeLight& l = lights[j];
        Vec3 wi = kind == LightTreeKind::Directional ? l.p : normalize(l.p - x);
        double d2 = length_squared(l.p - x);
        // Omni lights on reflect-only glossy surfaces send nothing below their plane.
        double gt = kind == LightTreeKind::Directional ? 1.0
                    : kind == LightTreeKind::Omni     ? (l.hemisphere && !(dot(l.n, -wi) > 0.f) ? 0.0 : 1.0 / d2)
                                                      : std::max(0.f, dot(l.n, -wi)) / d2;
        check(gt, g, "geometric (light)", i), ++geo_checks;
        check(true_material(wi), mb.f_cos, "material (light)", i), ++mat_checks;
      }
      // Random points of the box, and normals of the cone.
      for (int k = 0; k < 4; ++k) {
        Vec3 e = t.hi(i) - t.lo(i);
        Vec3 y = t.lo(i) + Vec3(rng.next_float() * e.x, rng.next_float() * e.y, rng.next_float() * e.z);
        if (kind == LightTreeKind::Directional) {
          if (length(y) < 1e-3f) continue;
          check(true_material(normalize(y)), mb.f_cos, "material (box)", i), ++mat_checks;
          continue;
        }
        Vec3 w = normalize(y - x);
        double d2 = length_squared(y - x);
        check(true_material(w), mb.f_cos, "material (box)", i), ++mat_checks;
        if (kind == LightTreeKind::Omni && t.cos_half(i) > -1.f) ++omni_cones;
        if (t.cos_half(i) > -1.f) {  // oriented, or omni with hemispherical lights only
          Frame f = Frame::from_normal(t.axis(i));
          Vec3 n = f.to_world(square_to_uniform_cone(Vec2(rng.next_float(), rng.next_float()), t.cos_half(i)));
          double truth = kind == LightTreeKind::Oriented ? std::max(0.f, dot(n, -w)) / d2 : (dot(n, -w) > 0.f ? 1.0 / d2 : 0.0);
          check(truth, g, "geometric (box, cone)", i), ++geo_checks;
        } else {
          check(1.0 / d2, g, "geometric (box)", i), ++geo_checks;
        }
      }
      // The sum of what the node's lights send (visibility 1), through the kernel itself.
      double sum_unb = 0, sum_b = 0;
      for (uint32_t j : below[i]) {
        sum_unb += unbounded.eval(s, r, set.vpls[j]).value.luminance();
        sum_b += bounded.eval(s, r, set.vpls[j]).value.luminance();
      }
      check(sum_unb, cluster_bound(rb_unb, t, i), "cluster (unbounded G)", i);
      check(sum_b, cluster_bound(rb_b, t, i), "cluster (G <= 2)", i);
      sum_checks += 2;
      // The estimate's error, |representative * w_C / w_rep - the sum|, against the error bound.
      if (!t.is_leaf(i) && t.rep_weight(i) > 0.f) {
        const double scale = double(t.weight(i)) / double(t.rep_weight(i));
        for (auto [kern, sum, rb] : {std::tuple{&unbounded, sum_unb, &rb_unb}, std::tuple{&bounded, sum_b, &rb_b}}) {
          const double est = kern->eval(s, r, set.vpls[t.rep(i)]).value.luminance() * scale;
          const float bound = cluster_bound(*rb, t, i);
          if (est > bound * (1.0 + 1e-5)) ++rep.estimate_above_bound;
          if (std::abs(est - sum) > bound * (1.0 + 1e-5) + 1e-12) ++rep.error_above_bound;
          check(std::abs(est - sum), cluster_error_bound(bound, float(est)), "cluster error", i);
        }
      }
    }
  }
  std::printf("[ bounds ] %zu geometric, %zu material, %zu cluster checks (%zu Lambertian, %zu glossy receivers); "
              "largest true/bound %.4f; %.1f%% of geometric bounds finite\n",
              geo_checks, mat_checks, sum_checks, lambertian, glossy, worst,
              100.0 * double(finite) / double(t.node_count() * ((receivers.size() + 1) / 2)));
  std::printf("[ bounds ] %zu receiver-node pairs used the off-mirror material bound, %zu the grazing or f_max cos one, "
              "%zu were tighter by the half vector\n",
              off_mirror, rep.below_peak, rep.half_vector);
  std::printf("[ bounds ] %zu cluster estimates above their bound on the true sum, %zu errors above it\n",
              rep.estimate_above_bound, rep.error_above_bound);
  return rep;
}

}  // namespace

TEST(LightcutsBounds, GeometricMaterialAndClusterBoundsAreNeverExceeded) {
  // Receivers on Lambertian, Phong and rough-metal surfaces.
  const BoundsReport r = check_bounds(mixed_scene(8));
  EXPECT_GT(r.lambertian, 5u);
  EXPECT_GT(r.glossy, 5u);
  EXPECT_GT(r.worst, 0.5);        // the bounds are tight somewhere (leaves: exact)
  EXPECT_GT(r.omni_cones, 100u);  // glossy VPLs' half-space cones were exercised
  EXPECT_GT(r.off_mirror, 100u);  // and the receivers' off-mirror material bound
  EXPECT_GT(r.half_vector, 100u);  // and their half-vector bands
}

TEST(LightcutsBounds, BoundsHoldOnARoughPlasticFloorAndAPrincipledBox) {
  // The same checks with the floor rough plastic and the short box principled: VPLs on the
  // receiver's own floor (the grazing and f_max bounds), glossy VPLs with a Lambertian part
  // (the lambert cos_y + lobe split) and the Fresnel-weighted D bound.
  const BoundsReport r = check_bounds(mixed_scene(8, true));
  EXPECT_GT(r.glossy, 12u);
  EXPECT_GT(r.worst, 0.5);
  EXPECT_GT(r.off_mirror, 100u);
  EXPECT_GT(r.below_peak, 100u);
  EXPECT_GT(r.half_vector, 100u);
  // Glossy VPLs of the floor and the boxes share clusters: some estimates overshoot the bound on
  // the true sum, and some errors would (the error bound takes the estimate too).
  EXPECT_GT(r.estimate_above_bound, 5u);
  EXPECT_GT(r.error_above_bound, 0u);
}

namespace {

struct Comparison {
  std::vector<double> lc, bf;
  double avg_cut = 0, max_cut = 0, rays_per_receiver = 0;
};

Comparison compare_with_brute_force(const Scene& s, const VPLSet& set, const VPLEvaluator& ev, VPLKernel& kernel,
                                    const std::vector<Receiver>& receivers) {
  kernel.prepare(s, set);
  BruteForceEvaluator bf;
  EvalScratch scratch;
  Comparison c;
  ShadeCounts lc_counts;
  for (const Receiver& r : receivers) {
    ShadeCounts bc;
    c.lc.push_back(ev.shade(s, r, set, kernel, scratch, lc_counts).luminance());
    c.bf.push_back(bf.shade(s, r, set, kernel, scratch, bc).luminance());
  }
  c.avg_cut = double(lc_counts.cut_size) / double(receivers.size());
  c.max_cut = double(lc_counts.max_cut_size);
  c.rays_per_receiver = double(lc_counts.shadow_rays) / double(receivers.size());
  return c;
}

}  // namespace

TEST(Lightcuts, EqualsBruteForceAtZeroThreshold) {
  Scene s = mixed_scene(16);
  VPLSet set = make_vpls(s, 1500, 8);
  std::vector<Receiver> receivers = camera_receivers(s);
  for (float b : {kInfinity, 2.f}) {
    LightcutsOptions o;
    o.threshold = 1e-7f;
    o.max_cut = int(set.size());
    LightcutsEvaluator lc(o);
    lc.prepare(s, set);
    PointVPLKernel kernel(b, kInfinity);
    Comparison c = compare_with_brute_force(s, set, lc, kernel, receivers);
    double worst = 0;
    for (size_t i = 0; i < receivers.size(); ++i) {
      EXPECT_NEAR(c.lc[i], c.bf[i], 1e-4 * c.bf[i] + 1e-9) << "receiver " << i << " G bound " << b;
      if (c.bf[i] > 0) worst = std::max(worst, std::abs(c.lc[i] - c.bf[i]) / c.bf[i]);
    }
    std::printf("[ lightcuts 1e-7 ] G bound %g: %zu lights, average cut %.1f, max %.0f, worst relative error %.2e\n",
                double(b), set.size(), c.avg_cut, c.max_cut, worst);
  }
}

TEST(Lightcuts, TwoPercentErrorAgainstBruteForce) {
  // Walter's criterion bounds each cluster's error by 2% of the total, not the total error:
  // the sum over the cut may exceed 2%, and where it does the sum of the cut's bounds (a
  // guarantee, visibility included) must still hold.
  Scene s = cornell(16);
  VPLSet set = make_vpls(s, 6000, 12);
  std::vector<Receiver> receivers = camera_receivers(s);
  LightcutsEvaluator lc(LightcutsOptions{});
  lc.prepare(s, set);
  PointVPLKernel kernel(kInfinity, kInfinity);
  kernel.prepare(s, set);
  BruteForceEvaluator bf;
  EvalScratch scratch;
  ShadeCounts counts;
  size_t over = 0, far_over = 0, lit = 0;
  std::vector<double> errors;
  for (const Receiver& r : receivers) {
    ShadeCounts bc;
    CutResult cr;
    double l = lc.shade_cut(s, r, set, kernel, counts, &cr, nullptr).luminance();
    const double bound = cr.error_bound;
    double b = bf.shade(s, r, set, kernel, scratch, bc).luminance();
    EXPECT_LE(std::abs(l - b), bound * (1 + 1e-5) + 1e-6 * b + 1e-12);
    if (!(b > 1e-4)) continue;  // unlit corners: relative error means nothing there
    double e = std::abs(l - b) / b;
    ++lit;
    errors.push_back(e);
    if (e > 0.02) ++over;
    if (e > 0.05) ++far_over;
  }
  std::sort(errors.begin(), errors.end());
  const double n = double(receivers.size());
  double frac = double(over) / double(lit), far = double(far_over) / double(lit);
  std::printf("[ lightcuts 2%% ] %zu lights, %zu lit receivers: average cut %.1f (max %llu), %.1f shadow rays/receiver; "
              "error median %.4f, 90th percentile %.4f, max %.4f; %.1f%% of receivers above 2%%, %.1f%% above 5%%\n",
              set.size(), lit, double(counts.cut_size) / n, (unsigned long long)counts.max_cut_size,
              double(counts.shadow_rays) / n, errors[errors.size() / 2], errors[errors.size() * 9 / 10], errors.back(),
              100.0 * frac, 100.0 * far);
  EXPECT_LT(errors[errors.size() / 2], 0.02);
  EXPECT_LT(frac, 0.25);
  EXPECT_LT(far, 0.02);
  EXPECT_LT(double(counts.cut_size) / n, 0.1 * double(set.size()));  // far fewer than brute force's 6000
  EXPECT_LE(counts.max_cut_size, 1000u);
}

TEST(Lightcuts, ErrorStaysWithinTheCutsBoundOnGlossyScenes) {
  // The same guarantee with glossy receivers and glossy VPLs (rough-plastic floor, principled
  // box), where a cluster's estimate can exceed its bound on the true sum (the glossy split):
  // |Lightcuts - brute force| <= the cut's error bounds, visibility included, per receiver, for
  // cuts from a few nodes to the 2% default and with the kernel's clamp.
  Scene s = mixed_scene(16, true);
  VPLSet set = make_vpls(s, 3000, 17);
  std::vector<Receiver> receivers = camera_receivers(s);
  BruteForceEvaluator bf;
  EvalScratch scratch;
  size_t checked = 0;
  for (float g_bound : {kInfinity, 5.f}) {
    PointVPLKernel kernel(g_bound, kInfinity);
    kernel.prepare(s, set);
    std::vector<double> truth;
    for (const Receiver& r : receivers) {
      ShadeCounts bc;
      truth.push_back(bf.shade(s, r, set, kernel, scratch, bc).luminance());
    }
    for (int max_cut : {4, 16, 64, 1000}) {
      LightcutsOptions o;
      o.max_cut = max_cut;
      LightcutsEvaluator lc(o);
      lc.prepare(s, set);
      for (size_t i = 0; i < receivers.size(); ++i) {
        ShadeCounts counts;
        CutResult cr;
        const double l = lc.shade_cut(s, receivers[i], set, kernel, counts, &cr, nullptr).luminance();
        EXPECT_LE(std::abs(l - truth[i]), cr.error_bound * (1 + 1e-5) + 1e-6 * truth[i] + 1e-12)
            << "receiver " << i << " max_cut " << max_cut << " b " << g_bound;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1500u);
}

TEST(StochasticLightcuts, FewSeedsStayCloseOnAGlossyFloor) {
  // Variance, not bias: on a rough-plastic floor lit by VPLs on that floor, 8 seeds of cut 32
  // stay close to brute force. Tightening the floor's bounds in the cut selection (the grazing
  // bounds) or splitting its tree by mirror direction made this estimator far noisier in the
  // Modern Hall (stochastic_lightcuts.cpp); this is the small-scene guard.
  Scene s = mixed_scene(16, true);
  VPLSet set = make_vpls(s, 4000, 8);
  std::vector<Receiver> receivers = camera_receivers(s);
  PointVPLKernel kernel(10.f, kInfinity);
  kernel.prepare(s, set);
  StochasticLightcutsEvaluator slc(StochasticLightcutsOptions{});
  slc.prepare(s, set);
  BruteForceEvaluator bf;
  EvalScratch scratch;
  ShadeCounts counts;
  double sq = 0, ref2 = 0, worst = 0;
  constexpr int kSeeds = 8;
  for (const Receiver& r : receivers) {
    const double ref = bf.shade(s, r, set, kernel, scratch, counts).luminance();
    double mean = 0;
    for (int seed = 1; seed <= kSeeds; ++seed) {
      slc.set_seed(uint64_t(seed));
      mean += slc.shade(s, r, set, kernel, scratch, counts).luminance() / kSeeds;
    }
    sq += (mean - ref) * (mean - ref);
    ref2 += ref * ref;
    if (ref > 1e-3) worst = std::max(worst, std::abs(mean - ref) / ref);
  }
  const double rel = sq / ref2;  // relative MSE of the 8-seed mean, image-wide
  std::printf("[ stochastic lightcuts ] glossy floor, %zu receivers, 8 seeds of cut 32: relMSE %.5f, worst pixel %.3f\n",
              receivers.size(), rel, worst);
  EXPECT_LT(rel, 0.04);  // 0.0126 now; 0.151 with the grazing bounds and mirror keys back in
}

TEST(StochasticLightcuts, AverageOverSeedsConvergesToBruteForce) {
  // G bounded (b = 10) as instant radiosity runs it: unbounded G has a heavy-tailed variance
  // near corners for any estimator that samples VPLs.
  Scene s = mixed_scene(8);
  VPLSet set = make_vpls(s, 1000, 4);
  std::vector<Receiver> receivers = camera_receivers(s);
  PointVPLKernel kernel(10.f, kInfinity);
  kernel.prepare(s, set);
  StochasticLightcutsOptions o;
  o.cut_size = 8;
  StochasticLightcutsEvaluator slc(o);
  slc.prepare(s, set);
  BruteForceEvaluator bf;
  EvalScratch scratch;
  std::vector<double> ref, sum(receivers.size(), 0.0);
  for (const Receiver& r : receivers) {
    ShadeCounts c;
    ref.push_back(bf.shade(s, r, set, kernel, scratch, c).luminance());
  }
  ShadeCounts counts;
  auto mean_error = [&](int n) {
    double e = 0, total_ref = 0;
    for (size_t i = 0; i < receivers.size(); ++i) {
      e += std::abs(sum[i] / n - ref[i]);
      total_ref += ref[i];
    }
    return e / total_ref;  // mean absolute error relative to the mean
  };
  double err_16 = 0, err_final = 0;
  double bias = 0, total_ref = 0;
  constexpr int kSeeds = 400;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    slc.set_seed(uint64_t(seed));
    for (size_t i = 0; i < receivers.size(); ++i) sum[i] += slc.shade(s, receivers[i], set, kernel, scratch, counts).luminance();
    if (seed == 16) err_16 = mean_error(16);
  }
  err_final = mean_error(kSeeds);
  for (size_t i = 0; i < receivers.size(); ++i) bias += sum[i] / kSeeds - ref[i], total_ref += ref[i];
  double calls = double(kSeeds) * double(receivers.size());
  std::printf("[ stochastic lightcuts ] cut_size 8, %zu lights: mean relative error %.4f after 16 seeds, %.4f after %d; "
              "image-mean bias %.4f; average cut %.1f, %.1f shadow rays/receiver\n",
              set.size(), err_16, err_final, kSeeds, bias / total_ref, double(counts.cut_size) / calls,
              double(counts.shadow_rays) / calls);
  EXPECT_LT(err_final, 0.35 * err_16);  // 1/sqrt(25) = 0.2 for an unbiased estimator
  EXPECT_LT(err_final, 0.04);
  EXPECT_LT(std::abs(bias / total_ref), 0.01);
  EXPECT_LE(counts.max_cut_size, 8u);
}

TEST(Lightcuts, MethodsThroughInstantRadiosity) {
  Scene s = cornell(16);
  auto render = [&](const std::string& method, std::vector<std::pair<std::string, std::string>> kv, RenderStats& st) {
    ParamSet p;
    for (auto& [k, v] : kv) p.set(k, v, "test");
    std::unique_ptr<Integrator> integ = create_integrator(method, p);
    EXPECT_TRUE(p.unused().empty());
    RenderOptions opt;
    opt.spp = integ->total_spp(1, false);
    opt.seed = 5;
    return render_scene(s, *integ, opt, st).image;
  };
  RenderStats s_bf, s_lc, s_slc;
  Image bf = render("ir", {{"vpls", "800"}, {"direct", "vpl"}}, s_bf);
  Image lc = render("lightcuts", {{"vpls", "800"}, {"threshold", "1e-7"}, {"max_cut", "100000"}}, s_lc);
  Image slc = render("stochastic-lightcuts", {{"vpls", "800"}, {"cut_size", "16"}}, s_slc);
  double diff = 0, total = 0, sdiff = 0;
  for (int y = 0; y < bf.height; ++y)
    for (int x = 0; x < bf.width; ++x) {
      diff += std::abs(lc.at(x, y).luminance() - bf.at(x, y).luminance());
      sdiff += slc.at(x, y).luminance() - bf.at(x, y).luminance();
      total += bf.at(x, y).luminance();
    }
  EXPECT_LT(diff / total, 1e-4);
  EXPECT_LT(std::abs(sdiff) / total, 0.1);  // one seed: unbiased, only the noise of 16 samples
  for (const char* key : {"avg_cut_size", "max_cut_size", "shadow_rays_per_receiver", "light_tree_bytes_per_light"})
    EXPECT_TRUE(s_lc.values.count(key)) << key;
  EXPECT_LE(s_slc.values["max_cut_size"], 16.0);
  EXPECT_TRUE(s_lc.seconds.count("light_tree"));
  EXPECT_TRUE(s_bf.values.count("shadow_rays_per_receiver"));
  EXPECT_FALSE(s_bf.values.count("avg_cut_size"));

  // Parameters: strict names and ranges.
  ParamSet p;
  p.set("threshold", "0.05", "test");
  create_integrator("ir", p);
  ASSERT_EQ(p.unused().size(), 1u);  // brute force has no threshold
  EXPECT_EQ(p.unused()[0].rfind("threshold", 0), 0u);
  for (auto [k, v] : std::vector<std::pair<std::string, std::string>>{
           {"evaluator", "cuts"}, {"threshold", "1.5"}, {"threshold", "-0.1"}, {"max_cut", "0"}}) {
    ParamSet q;
    q.set(k, v, "test");
    EXPECT_THROW(create_integrator("lightcuts", q), Error) << k << "=" << v;
  }
  ParamSet q;
  q.set("cut_size", "0", "test");
  EXPECT_THROW(create_integrator("stochastic-lightcuts", q), Error);
}
