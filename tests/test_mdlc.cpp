// Multidimensional Lightcuts (Walter et al. 2006, §6.5): with threshold -> 0 the cut through
// gather tree x light tree equals per-sample brute force averaged over the pixel's samples;
// at 2% most pixels stay within a few percent of it, with fewer node pairs per pixel than
// spp separate lightcuts would take. The `mdlc` method row matches instant radiosity's brute
// force image (same VPLs, same camera samples, thin lens included) at threshold 0.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>

#include "core/rng.h"
#include "integrators/instant_radiosity.h"
#include "lightcuts_test_util.h"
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
    // Glossy VPLs' spiky lobes keep MDLC's product cuts large: 1656 pairs per pixel against
    // 8 x 287 for separate lightcuts (it was 1084 only while a fixed cap of 2000 cut them short).
    // Separate cuts bound a glossy receiver's lobe by its half vector (lightcut_bounds.h),
    // which took them from 8 x 329 to 8 x 287; gather clusters bound it by its peak.
    EXPECT_LT(a.pairs_per_pixel, (which == 2 ? 0.8 : 0.5) * a.lc_per_pixel);
  }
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
  // A parameter of another evaluator is an error, not silently ignored.
  ParamSet bad;
  bad.set("evaluator", "lightcuts", "test");
  EXPECT_THROW(create_integrator("mdlc", bad), Error);
  ParamSet bad_spp;
  bad_spp.set("spp", "0", "test");
  EXPECT_THROW(create_integrator("mdlc", bad_spp), Error);
}
