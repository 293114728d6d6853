// Multidimensional Lightcuts (Walter et al. 2006, §6.5): with threshold -> 0 the cut through
// gather tree x light tree equals per-sample brute force averaged over the pixel's samples;
// at 2% most pixels stay within a few percent of it, with fewer node pairs per pixel than
// spp separate lightcuts would take. The `mdlc` method row matches instant radiosity's brute
// force image (same VPLs, same camera samples, thin lens included) at threshold 0.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <cmath>

#include "core/rng.h"
#include "integrators/many_light.h"
#include "lightcuts_test_util.h"
#include "manylight/evaluate/gather_tree.h"
#include "manylight/evaluate/lightcuts.h"
#include "manylight/evaluate/multidimensional_lightcuts.h"
#include "manylight/kernel/point_vpl.h"
#include "render/render_loop.h"
#include "core/image.h"

using namespace ml;
using lightcuts_test::cornell;
using lightcuts_test::make_vpls;
using lightcuts_test::mixed_scene;

namespace {

// spp jittered camera samples per pixel (stratified over the pixel), each a receiver of
// weight 1/spp when it hits a surface that can be shaded.
std::vector<std::vector<GatherSample>> pixel_samples(const Scene& s, int spp, uint64_t seed) {
  std::vector<std::vector<GatherSample>> out(size_t(s.film.width) * size_t(s.film.height));
  PCG32 rng(seed, 1);
  for (int y = 0; y < s.film.height; ++y)
    for (int x = 0; x < s.film.width; ++x)
      for (int k = 0; k < spp; ++k) {
        Vec2 px(float(x) + rng.next_float(), float(y) + rng.next_float());
        Ray ray = s.camera.generate_ray(px, Vec2(rng.next_float(), rng.next_float()));
        SurfaceInteraction si;
        if (!s.intersect(ray, si) || !si.bsdf->has_non_delta()) continue;
        Receiver r{si, si.to_local(-ray.d), BSDFContext{si.uv, TransportMode::Radiance}};
        prepare_receiver(r);
        out[size_t(y) * size_t(s.film.width) + size_t(x)].push_back(GatherSample{r, RGB(1.f / float(spp))});
      }
  return out;
}

RGB brute(const Scene& s, const std::vector<GatherSample>& samples, const VPLSet& vpls, const VPLKernel& k) {
  RGB sum(0.f);
  for (const GatherSample& g : samples)
    for (size_t j = 0; j < vpls.size(); ++j) {
      KernelEval e = k.eval_index(s, g.r, vpls, j);
      if (e.valid() && !s.occluded(e.shadow)) sum += g.weight * e.value;
    }
  return sum;
}

}  // namespace

TEST(MultidimensionalLightcuts, ZeroThresholdEqualsBruteForceOverThePixelSamples) {
  for (int which = 0; which < 2; ++which) {
    Scene s = which == 0 ? cornell(6) : mixed_scene(6);
    VPLSet vpls = make_vpls(s, 250, 5 + uint64_t(which));
    for (float b : {kInfinity, 20.f}) {
      PointVPLKernel kernel(b, kInfinity);
      kernel.prepare(s, vpls);
      MDLCOptions o;
      o.threshold = 0.f;
      o.max_cut = 1 << 24;
      MultidimensionalLightcuts m(o);
      m.prepare(s, vpls);
      auto px = pixel_samples(s, 4, 3);
      double sum_err = 0;
      for (size_t i = 0; i < px.size(); ++i) {
        MDLCCounts c;
        RGB got = m.shade_pixel(s, px[i], vpls, kernel, c), want = brute(s, px[i], vpls, kernel);
        for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(got[ch], want[ch], 1e-3f * want[ch] + 1e-6f) << which << " " << i;
        EXPECT_LE(c.error_bound, 1e-9) << "threshold 0 refines every pair with a nonzero bound";
        sum_err += std::abs(double(got.luminance() - want.luminance()));
      }
      EXPECT_LT(sum_err, 1e-2);
    }
  }
}

namespace {

struct AccuracyStats {
  int pixels = 0;
  double within2 = 0, within5 = 0, within10 = 0, median = 0, mean_signed = 0;
  double lc_within2 = 0, lc_within5 = 0;
  double pairs_per_pixel = 0, rays_per_pixel = 0, lc_per_pixel = 0, lc_per_receiver = 0;
  int bound_violations = 0;
};

// MDLC at the default 2% against brute force per pixel, and Lightcuts (2%) per receiver
// averaged over the pixel, on the same receivers.
AccuracyStats accuracy(const Scene& s, size_t n_vpls, int spp, const char* label) {
  VPLSet vpls = make_vpls(s, n_vpls, 9);
  PointVPLKernel kernel(20.f, kInfinity);
  kernel.prepare(s, vpls);
  MDLCOptions o;  // 2%, Walter's default
  MultidimensionalLightcuts m(o);
  m.prepare(s, vpls);
  LightcutsOptions lo;
  lo.max_cut = MDLCOptions::kPairsPerSample;
  LightcutsEvaluator lc(lo);
  lc.prepare(s, vpls);
  auto px = pixel_samples(s, spp, 4);
  AccuracyStats a;
  std::vector<double> errors;
  uint64_t pairs = 0, lc_cut = 0, receivers = 0, rays = 0;
  for (size_t i = 0; i < px.size(); ++i) {
    if (px[i].empty()) continue;
    MDLCCounts c;
    RGB got = m.shade_pixel(s, px[i], vpls, kernel, c), want = brute(s, px[i], vpls, kernel);
    pairs += c.pairs;
    rays += c.shadow_rays;
    RGB lc_pixel(0.f);
    for (const GatherSample& g : px[i]) {
      EvalScratch scratch;
      ShadeCounts sc;
      lc_pixel += g.weight * lc.shade(s, g.r, vpls, kernel, scratch, sc);
      lc_cut += sc.cut_size;
      ++receivers;
    }
    const double wl = want.luminance(), e = std::abs(double(got.luminance()) - wl);
    // The final cut's summed pair bounds bound the error (visibility included).
    if (e > c.error_bound * (1 + 1e-3) + 1e-6) ++a.bound_violations;
    if (wl < 1e-4) continue;  // unlit: a relative error means nothing there
    ++a.pixels;
    errors.push_back(e / wl);
    a.mean_signed += (double(got.luminance()) - wl) / wl;
    a.within2 += e <= 0.02 * wl;
    a.within5 += e <= 0.05 * wl;
    a.within10 += e <= 0.10 * wl;
    const double el = std::abs(double(lc_pixel.luminance()) - wl);
    a.lc_within2 += el <= 0.02 * wl;
    a.lc_within5 += el <= 0.05 * wl;
  }
  const double n = std::max(1, a.pixels);
  for (double* v : {&a.within2, &a.within5, &a.within10, &a.mean_signed, &a.lc_within2, &a.lc_within5}) *v /= n;
  std::sort(errors.begin(), errors.end());
  a.median = errors.empty() ? 0.0 : errors[errors.size() / 2];
  a.pairs_per_pixel = double(pairs) / double(px.size());
  a.rays_per_pixel = double(rays) / double(px.size());
  a.lc_per_pixel = double(lc_cut) / double(px.size());
  a.lc_per_receiver = double(lc_cut) / double(std::max<uint64_t>(1, receivers));
  std::printf("[mdlc %s] %zu VPLs, %d lit pixels x %d samples: pixels within 2%% %.3f, 5%% %.3f, 10%% %.3f, median "
              "error %.4f, mean signed %.4f; %.1f pairs and %.1f shadow rays per pixel vs spp x lightcut %.1f "
              "(%.1f per receiver; its pixel averages within 2%% %.3f, 5%% %.3f)\n",
              label, vpls.size(), a.pixels, spp, a.within2, a.within5, a.within10, a.median, a.mean_signed,
              a.pairs_per_pixel, a.rays_per_pixel, a.lc_per_pixel, a.lc_per_receiver, a.lc_within2, a.lc_within5);
  return a;
}

}  // namespace

TEST(MultidimensionalLightcuts, TwoPercentKeepsPixelsCloseWithFewerPairsThanSeparateCuts) {
  // The third scene has a rough-plastic floor and a principled box: glossy VPLs whose split,
  // off-mirror bounds (glossy_node_weight) MDLC uses toward whole gather clusters.
  for (int which = 0; which < 3; ++which) {
    Scene s = which == 0 ? cornell(16) : mixed_scene(16, which == 2);
    AccuracyStats a = accuracy(s, 3000, 8, which == 0 ? "cornell" : which == 1 ? "mixed" : "glossy floor");
    EXPECT_EQ(a.bound_violations, 0);
    EXPECT_GT(a.pixels, 150);
    EXPECT_LT(std::abs(a.mean_signed), 0.01) << "unbiased over the representatives";
    EXPECT_GT(a.within5, 0.65);
    EXPECT_GT(a.within10, 0.88);
    EXPECT_LT(a.median, 0.04);
    // The glossy floor: 747 pairs per pixel against 8 x 287 for separate lightcuts, since
    // gather clusters bound a glossy receiver's lobe by its half vector as separate cuts do
    // (1656 when they bounded it by its peak).
    EXPECT_LT(a.pairs_per_pixel, 0.5 * a.lc_per_pixel);
  }
}

TEST(MultidimensionalLightcuts, PairBoundsCoverTheUnshadowedPixel) {
  // Every final cut partitions a pixel's (sample, VPL) pairs: its pair bounds plus its exact
  // pairs' values, both without visibility, hold the pixel's unshadowed sum, and its bounds
  // hold the estimate's error. Glossy receivers (rough-plastic floor, principled box) seen
  // through a thin lens, so that a gather cluster's wo spread and half-vector bands are used;
  // cuts from coarse (a few pairs) to the 2% default.
  Scene s = mixed_scene(12, true);
  s.camera.aperture_radius = 0.1f;
  s.camera.focus_distance = 3.f;
  VPLSet vpls = make_vpls(s, 2000, 5);
  size_t tight = 0, pixels = 0;
  double worst = 0;
  for (float g_bound : {kInfinity, 20.f}) {
    PointVPLKernel kernel(g_bound, kInfinity);
    kernel.prepare(s, vpls);
    const auto px = pixel_samples(s, 8, 6);
    for (int max_cut : {2, 8, 32, 0}) {
      MDLCOptions o;
      o.max_cut = max_cut;
      MultidimensionalLightcuts m(o);
      m.prepare(s, vpls);
      for (const auto& samples : px) {
        if (samples.empty()) continue;
        MDLCCounts c;
        m.shade_pixel(s, samples, vpls, kernel, c);
        double unshadowed = 0;
        for (const GatherSample& g : samples)
          for (size_t j = 0; j < vpls.size(); ++j)
            unshadowed += (g.weight * kernel.eval_index(s, g.r, vpls, j).value).luminance();
        const double covered = c.error_bound + c.exact_unshadowed;
        EXPECT_LE(unshadowed, covered * (1 + 1e-4) + 1e-9) << "max_cut " << max_cut << " b " << g_bound;
        ++pixels;
        if (max_cut == 0) worst = std::max(worst, unshadowed / covered);
        // Bounds within 4x of the truth: a bound too small by that would fail here.
        if (max_cut == 0 && unshadowed > 0.25 * covered) ++tight;
      }
    }
  }
  std::printf("[mdlc bounds] %zu pixel cuts; at 2%%, %zu with bounds within 4x of the unshadowed sum, largest "
              "unshadowed / bounds %.3f\n",
              pixels, tight, worst);
  EXPECT_GT(pixels, 400u);
  EXPECT_GT(tight, 30u);
}

TEST(MultidimensionalLightcuts, EveryPairBoundHoldsItsTrueSum) {
  // For every (gather node, light node) pair: the sum over its samples and lights of what
  // they send with visibility 1, and its representatives' estimate, lie below pair_bound.
  // Glossy receivers (rough-plastic floor, principled box) through a wide thin lens, in gather
  // sets of 3x3 pixels and of single points seen from two directions far apart, so that the
  // half-vector bands of glossy gather clusters and their wo cones are exercised (a cone left
  // at its axis fails ~10^4 checks).
  Scene s = mixed_scene(10, true);
  s.camera.aperture_radius = 0.6f;  // wide: a pixel's samples see it from ~20 degrees apart
  s.camera.focus_distance = 2.f;
  VPLSet vpls = make_vpls(s, 300, 7);
  LightTree tree;
  tree.build(s, vpls, 3);
  size_t checks = 0, glossy_checks = 0;
  double worst_glossy = 0;
  for (float g_bound : {kInfinity, 20.f}) {
    PointVPLKernel kernel(g_bound, kInfinity);
    kernel.prepare(s, vpls);
    // Gather sets of 3x3 pixels' samples: wo spread over ~10 degrees (and the lens).
    const auto px = pixel_samples(s, 4, 8);
    std::vector<std::vector<GatherSample>> sets;
    for (int by = 0; by + 3 <= s.film.height; by += 3)
      for (int bx = 0; bx + 3 <= s.film.width; bx += 3) {
        sets.emplace_back();
        for (int y = by; y < by + 3; ++y)
          for (int x = bx; x < bx + 3; ++x)
            for (const GatherSample& g : px[size_t(y) * size_t(s.film.width) + size_t(x)]) sets.back().push_back(g);
      }
    // And sets of one point seen from two directions 100 degrees apart (glossy surfaces only):
    // the wo cone matters most there.
    for (const auto& pixel : px)
      for (const GatherSample& g : pixel) {
        if (g.r.si.bsdf->is_lambertian() || sets.size() > 400) continue;
        sets.emplace_back();
        for (float sign : {1.f, -1.f}) {
          Receiver r{g.r.si, Vec3(sign * std::sin(0.873f), 0.f, std::cos(0.873f)), g.r.ctx};
          prepare_receiver(r);
          sets.back().push_back(GatherSample{r, RGB(0.5f)});
        }
      }
    for (const auto& samples : sets) {
      GatherTree gt;
      for (uint32_t i = 0; i < samples.size(); ++i)
        if (GatherPoint p = make_gather_point(samples[i], i, kernel); p.a > 0.f) gt.pts.push_back(p);
      if (gt.pts.size() < 2) continue;
      gt.build(5);
      // Unshadowed entries, per gather point and VPL, and each gather node's members.
      std::vector<std::vector<double>> m(gt.pts.size(), std::vector<double>(vpls.size()));
      for (size_t i = 0; i < gt.pts.size(); ++i)
        for (size_t j = 0; j < vpls.size(); ++j)
          m[i][j] = (samples[gt.pts[i].sample].weight * kernel.eval_index(s, samples[gt.pts[i].sample].r, vpls, j).value)
                        .luminance();
      std::vector<std::vector<uint32_t>> members(gt.nodes.size());
      std::function<void(uint32_t, uint32_t)> collect = [&](uint32_t n, uint32_t into) {
        if (gt.nodes[n].leaf()) return members[into].push_back(gt.nodes[n].rep);
        collect(gt.nodes[n].left, into), collect(gt.nodes[n].right, into);
      };
      for (uint32_t n = 0; n < gt.nodes.size(); ++n) collect(n, n);
      for (uint32_t g = 0; g < gt.nodes.size(); ++g)
        for (uint32_t c = 0; c < tree.node_count(); ++c) {
          double truth = 0;
          for (uint32_t i : members[g])
            for (uint32_t l = c; l < tree.subtree_end(c); ++l)
              if (tree.is_leaf(l)) truth += m[i][tree.rep(l)];
          const GatherNode& gn = gt.nodes[g];
          const double w_c = tree.light_weight(tree.rep(c)), a_g = gt.pts[gn.rep].a;
          const double estimate = w_c > 0 && a_g > 0 ? m[gn.rep][tree.rep(c)] * (tree.weight(c) / w_c) * (gn.strength / a_g) : 0.0;
          const double bound = pair_bound(gn, tree, c, g_bound, nullptr);
          EXPECT_LE(truth, bound * (1 + 1e-4) + 1e-9) << "gather node " << g << " light node " << c;
          // (The estimate itself may exceed the bound where light nodes use the glossy split.)
          EXPECT_LE(std::abs(estimate - truth), cluster_error_bound(float(bound), float(estimate)) * (1 + 1e-4) + 1e-9)
              << "gather node " << g << " light node " << c;
          ++checks;
          if (!gn.all_lambertian && gn.wo_cos_half <= 1.f && bound > 0) {
            ++glossy_checks;
            worst_glossy = std::max(worst_glossy, truth / bound);
          }
        }
    }
  }
  std::printf("[mdlc bounds] %zu pair checks, %zu with glossy gather clusters (largest truth / bound %.3f)\n", checks,
              glossy_checks, worst_glossy);
  EXPECT_GT(glossy_checks, 20000u);
  EXPECT_GT(worst_glossy, 0.5) << "glossy gather bounds are tight somewhere";
}

TEST(MultidimensionalLightcuts, MethodRowMatchesInstantRadiosityBruteForceWithThinLens) {
  Scene s = cornell(8);
  s.camera.aperture_radius = 0.08f;  // receivers of one pixel spread over the lens' blur
  s.camera.focus_distance = 3.f;
  auto render = [&](const char* method, bool mdlc, const char* threshold = "0", const char* vpls = "150") {
    ParamSet p;
    p.set("vpls", vpls, "test");
    if (mdlc) {
      p.set("threshold", threshold, "test");
      if (std::string(threshold) == "0") p.set("max_cut", "1000000", "test");
      p.set("spp", "4", "test");
    } else {
      p.set("direct", "vpl", "test");
    }
    std::unique_ptr<Integrator> integ = create_integrator(method, p);
    EXPECT_TRUE(p.unused().empty());
    RenderOptions opt;
    opt.spp = integ->total_spp(4, true);
    opt.seed = 21;
    RenderStats st;
    Image img = render_scene(s, *integ, opt, st).image;
    return std::make_pair(img, st.values);
  };
  auto [ir, ir_stats] = render("ir", false);
  auto [md, md_stats] = render("mdlc", true);
  double diff = 0, total = 0;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(md.at(x, y)[c], ir.at(x, y)[c], 2e-3f * ir.at(x, y)[c] + 1e-5f);
      diff += std::abs(md.at(x, y).luminance() - ir.at(x, y).luminance());
      total += ir.at(x, y).luminance();
    }
  EXPECT_GT(total, 1.0);
  EXPECT_LT(diff, 1e-3 * total);
  EXPECT_GT(md_stats["avg_pairs_per_pixel"], 1.0);
  EXPECT_NEAR(md_stats["receivers_per_pixel"], 4.0, 1.0);
  // At the default 2% the image stays close to brute force (same VPLs and samples).
  auto [ir2, st_ir2] = render("ir", false, "0", "1000");
  auto [md2, st_md2] = render("mdlc", true, "0.02", "1000");
  auto [lc2, st_lc2] = render("lightcuts", false, "0", "1000");
  const double rel = compare_images(md2, ir2).rel_mse, rel_lc = compare_images(lc2, ir2).rel_mse;
  std::printf("[mdlc render] 8x8 thin-lens Cornell box, 1000 VPLs, 4 receivers/pixel at 2%%: relMSE %.2e vs brute "
              "force (lightcuts %.2e), %.1f pairs and %.1f shadow rays per pixel (lightcuts %.1f, brute force %.0f); image mean / "
              "brute force: mdlc %.4f, lightcuts %.4f\n",
              rel, rel_lc, st_md2["avg_pairs_per_pixel"], st_md2["shadow_rays_per_pixel"],
              4.0 * st_lc2["shadow_rays_per_receiver"], 4.0 * st_md2["vpls_per_pass"],
              double(md2.mean().luminance() / ir2.mean().luminance()), double(lc2.mean().luminance() / ir2.mean().luminance()));
  EXPECT_LT(rel, 2e-3);
  // One light tree (one choice of representatives) serves every pixel, so its estimates'
  // deviations are shared and do not average out over the image, for Lightcuts as for MDLC.
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(md2.mean()[c] / ir2.mean()[c], 1.0, 0.06) << c;
  // A parameter of another evaluator is left unread (the command line then refuses it), and
  // the preset's evaluator is a stage choice like any other.
  ParamSet other;
  other.set("reconstruction", "4", "test");
  create_integrator("mdlc", other);
  EXPECT_EQ(other.unused().size(), 1u);
  ParamSet switched;
  switched.set("evaluator", "lightcuts", "test");
  EXPECT_NE(create_integrator("mdlc", switched)->to_string().find("evaluator: lightcuts"), std::string::npos);
  ParamSet bad_spp;
  bad_spp.set("spp", "0", "test");
  EXPECT_THROW(create_integrator("mdlc", bad_spp), Error);
}
