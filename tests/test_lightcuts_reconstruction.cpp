// Reconstruction cuts (Walter et al. 2005, §5): spacing 1 is Lightcuts, spacing 8 keeps the
// image with far fewer shadow rays, bad options, and the wiring through instant radiosity.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "integrators/instant_radiosity.h"
#include "lightcuts_test_util.h"
#include "manylight/evaluate/lightcuts.h"
#include "manylight/evaluate/reconstruction_cuts.h"
#include "manylight/kernel/point_vpl.h"
#include "render/render_loop.h"

using namespace ml;
using namespace lightcuts_test;

TEST(LightcutsReconstruction, SpacingOneIsLightcuts) {
  Scene s = cornell(12);
  VPLSet set = make_vpls(s, 1500, 2);
  PointVPLKernel kernel(kInfinity, kInfinity);
  kernel.prepare(s, set);
  LightcutsEvaluator lc(LightcutsOptions{});
  lc.prepare(s, set);
  ReceiverGrid g = camera_grid(s);
  ReconstructionOptions o;
  o.spacing = 1;
  ReconstructionCuts rc(lc, o);
  ReconstructionCounts counts;
  std::vector<RGB> img = rc.shade(s, g, set, kernel, counts);
  EXPECT_EQ(counts.reconstructed_count, 0u);
  EvalScratch scratch;
  for (size_t p = 0; p < img.size(); ++p) {
    if (!g.valid[p]) {
      EXPECT_TRUE(img[p].is_black());
      continue;
    }
    ShadeCounts c;
    EXPECT_EQ(img[p], lc.shade(s, g.receivers[p], set, kernel, scratch, c)) << "pixel " << p;
  }
}

TEST(LightcutsReconstruction, FewerShadowRaysSameImage) {
  // Spacing 8 on a 64x64 Cornell box: samples gather at edges (at this small size still a
  // third of the pixels; the share falls with resolution), the other pixels borrow
  // visibility; the image stays within a few percent of Lightcuts' with far fewer rays.
  Scene s = cornell(64);
  VPLSet set = make_vpls(s, 3000, 6);
  PointVPLKernel kernel(kInfinity, kInfinity);
  kernel.prepare(s, set);
  LightcutsEvaluator lc(LightcutsOptions{});
  lc.prepare(s, set);
  ReceiverGrid g = camera_grid(s);
  ReconstructionCuts rc(lc, ReconstructionOptions{});
  ReconstructionCounts counts;
  std::vector<uint8_t> is_sample;
  std::vector<RGB> img = rc.shade(s, g, set, kernel, counts, &is_sample);
  EvalScratch scratch;
  ShadeCounts lc_counts;
  double diff = 0, total = 0, worst = 0;
  size_t over_5 = 0;
  for (size_t p = 0; p < img.size(); ++p) {
    if (!g.valid[p]) continue;
    double ref = lc.shade(s, g.receivers[p], set, kernel, scratch, lc_counts).luminance();
    double e = std::abs(img[p].luminance() - ref);
    diff += e;
    total += ref;
    if (ref > 1e-3) {
      worst = std::max(worst, e / ref);
      if (e > 0.05 * ref) ++over_5;
    }
  }
  const double lc_rays = double(lc_counts.shadow_rays) / double(counts.sample_count + counts.reconstructed_count);
  const double sample_rays = double(counts.samples.shadow_rays) / double(counts.sample_count);
  const double rc_rays = double(counts.reconstructed.shadow_rays) / double(counts.reconstructed_count);
  const double all_rays = double(counts.samples.shadow_rays + counts.reconstructed.shadow_rays) /
                          double(counts.sample_count + counts.reconstructed_count);
  const double sample_cut = double(counts.samples.cut_size) / double(counts.sample_count);
  const double rc_cut = double(counts.reconstructed.cut_size) / double(counts.reconstructed_count);
  const double discarded = double(counts.reconstructed.discarded_clusters) / double(counts.reconstructed_count);
  std::printf("[ reconstruction cuts ] %zu samples, %zu reconstructed pixels: shadow rays per pixel %.1f (Lightcuts) -> "
              "%.1f (samples %.1f, reconstructed %.1f); cut %.1f (samples) / %.1f (reconstructed, %.1f clusters "
              "discarded); mean difference %.4f, worst %.3f, %zu pixels above 5%%\n",
              counts.sample_count, counts.reconstructed_count, lc_rays, all_rays, sample_rays, rc_rays, sample_cut,
              rc_cut, discarded, diff / total, worst, over_5);
  EXPECT_GT(counts.sample_count, 81u);  // the 9x9 grid, and more at the edges of walls and boxes
  EXPECT_LT(counts.sample_count, img.size() * 45 / 100);
  EXPECT_LT(rc_rays, 0.3 * sample_rays);
  EXPECT_LT(all_rays, 0.7 * lc_rays);
  EXPECT_LT(diff / total, 0.01);
  EXPECT_LT(double(over_5), 0.02 * double(counts.reconstructed_count));
}

TEST(LightcutsReconstruction, ClustersOccludedAtEveryCornerAreDiscardedInSponza) {
  // Walter et al. §5: a cluster that all four corner samples saw occluded is dropped whole,
  // so under Sponza's arcades (most of the light is behind stone) the reconstructed pixels'
  // cuts are far smaller than the samples', while the image stays Lightcuts'.
  Scene s = load_scene(std::string(MANYLIGHT_SHARED_DIR) + "/scenes/sponza-dabrovic/scene.xml");
  s.film.width = 96;
  s.film.height = 54;
  s.build();
  VPLSet set = make_vpls(s, 20000, 4);
  PointVPLKernel kernel(kInfinity, kInfinity);
  kernel.prepare(s, set);
  LightcutsEvaluator lc(LightcutsOptions{});
  lc.prepare(s, set);
  ReceiverGrid g = camera_grid(s);
  ReconstructionCuts rc(lc, ReconstructionOptions{});
  ReconstructionCounts counts;
  std::vector<RGB> img = rc.shade(s, g, set, kernel, counts);
  EvalScratch scratch;
  ShadeCounts lc_counts;
  double diff = 0, total = 0;
  for (size_t p = 0; p < img.size(); ++p) {
    if (!g.valid[p]) continue;
    double ref = lc.shade(s, g.receivers[p], set, kernel, scratch, lc_counts).luminance();
    diff += std::abs(img[p].luminance() - ref);
    total += ref;
  }
  ASSERT_GT(counts.reconstructed_count, 0u);
  const double sample_cut = double(counts.samples.cut_size) / double(counts.sample_count);
  const double rc_cut = double(counts.reconstructed.cut_size) / double(counts.reconstructed_count);
  const double discarded = double(counts.reconstructed.discarded_clusters) / double(counts.reconstructed_count);
  std::printf("[ reconstruction cuts ] Sponza 96x54, 2x10^4 VPLs: %zu samples, %zu reconstructed; cut %.1f (samples) / "
              "%.1f (reconstructed), %.1f clusters discarded per pixel; mean difference to Lightcuts %.4f\n",
              counts.sample_count, counts.reconstructed_count, sample_cut, rc_cut, discarded, diff / total);
  EXPECT_LT(rc_cut, 0.6 * sample_cut);
  EXPECT_GT(discarded, 10.0);
  EXPECT_EQ(counts.samples.discarded_clusters, 0u);  // samples run plain Lightcuts
  EXPECT_LT(diff / total, 0.02);
}

TEST(LightcutsReconstruction, BadOptionsAreErrors) {
  LightcutsEvaluator lc(LightcutsOptions{});
  for (ReconstructionOptions o : {ReconstructionOptions{0, 0.9f, 0.1f}, ReconstructionOptions{8, 1.5f, 0.1f},
                                  ReconstructionOptions{8, 0.9f, -1.f}})
    EXPECT_THROW(ReconstructionCuts(lc, o), Error);
  ReconstructionCuts rc(lc, ReconstructionOptions{});
  Scene s = cornell(4);
  VPLSet set;
  PointVPLKernel kernel(kInfinity, kInfinity);
  ReceiverGrid g;
  g.width = 4;
  g.height = 4;  // no receivers: inconsistent
  ReconstructionCounts counts;
  EXPECT_THROW(rc.shade(s, g, set, kernel, counts), Error);
}

TEST(LightcutsReconstruction, ThroughInstantRadiosity) {
  Scene s = cornell(48);
  auto render = [&](std::vector<std::pair<std::string, std::string>> kv, RenderStats& st) {
    ParamSet p;
    for (auto& [k, v] : kv) p.set(k, v, "test");
    std::unique_ptr<Integrator> integ = create_integrator("lightcuts", p);
    EXPECT_TRUE(p.unused().empty());
    RenderOptions opt;
    opt.spp = integ->total_spp(2, true);  // two samples per pixel: two grids per pass
    opt.seed = 9;
    return render_scene(s, *integ, opt, st).image;
  };
  RenderStats s_lc, s_rc;
  Image lc = render({{"vpls", "1500"}}, s_lc);
  Image rc = render({{"vpls", "1500"}, {"reconstruction", "8"}}, s_rc);
  double diff = 0, total = 0;
  for (int y = 0; y < lc.height; ++y)
    for (int x = 0; x < lc.width; ++x) {
      diff += std::abs(rc.at(x, y).luminance() - lc.at(x, y).luminance());
      total += lc.at(x, y).luminance();
    }
  std::printf("[ reconstruction cuts ] IR 48x48, 2 spp: shadow rays per receiver %.1f -> %.1f, %.0f%% samples, "
              "mean difference %.4f\n",
              s_lc.values["shadow_rays_per_receiver"], s_rc.values["shadow_rays_per_receiver"],
              100.0 * s_rc.values["reconstruction_sample_fraction"], diff / total);
  EXPECT_LT(diff / total, 0.01);
  EXPECT_LT(s_rc.values["shadow_rays_per_receiver"], 0.8 * s_lc.values["shadow_rays_per_receiver"]);
  EXPECT_GT(s_rc.values["reconstruction_sample_fraction"], 0.0);
  EXPECT_EQ(uint64_t(s_rc.samples), uint64_t(s_lc.samples));
  EXPECT_EQ(uint64_t(s_rc.camera_rays), uint64_t(s_lc.camera_rays));

  ParamSet bad;
  bad.set("reconstruction", "-1", "test");
  EXPECT_THROW(create_integrator("lightcuts", bad), Error);
  ParamSet unused;
  unused.set("reconstruction", "8", "test");
  create_integrator("ir", unused);  // brute force: no reconstruction cuts
  EXPECT_EQ(unused.unused().size(), 1u);
}
