// Reconstruction cuts (Walter et al. 2005, §5): spacing 1 is Lightcuts, spacing 8 keeps the
// image with far fewer shadow rays, bad options, and the wiring through instant radiosity.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "integrators/many_light.h"
#include "lightcuts_test_util.h"
#include "manylight/evaluate/lightcuts.h"
#include "manylight/evaluate/reconstruction_cuts.h"
#include "manylight/kernel/point_vpl.h"
#include "render/render_loop.h"

using namespace ml;
using namespace lightcuts_test;

namespace {

// An unbounded point kernel and default Lightcuts, both prepared for one VPL set.
struct Prepared {
  PointVPLKernel kernel{kInfinity, kInfinity};
  LightcutsEvaluator lc{LightcutsOptions{}};
  Prepared(const Scene& s, const VPLSet& set) {
    kernel.prepare(s, set);
    lc.prepare(s, set);
  }
};

// Reconstruction cuts (default options) over the camera grid of `s`, and plain Lightcuts at
// every valid pixel beside them (luminances, in the same order).
struct AgainstLightcuts {
  ReconstructionCounts counts;
  ShadeCounts lc_counts;  // plain Lightcuts over every valid pixel
  std::vector<double> rc, lc;
  size_t grid_pixels = 0;
  double mean_difference() const {
    double diff = 0, total = 0;
    for (size_t i = 0; i < rc.size(); ++i) diff += std::abs(rc[i] - lc[i]), total += lc[i];
    return diff / total;
  }
  // Per-pixel averages over the samples and over the reconstructed pixels.
  double per_sample(uint64_t v) const { return double(v) / double(counts.sample_count); }
  double per_reconstructed(uint64_t v) const { return double(v) / double(counts.reconstructed_count); }
};

AgainstLightcuts reconstruct_against_lightcuts(const Scene& s, const VPLSet& set) {
  Prepared prep(s, set);
  const PointVPLKernel& kernel = prep.kernel;
  const LightcutsEvaluator& lc = prep.lc;
  ReceiverGrid g = camera_grid(s);
  AgainstLightcuts out;
  std::vector<RGB> img = ReconstructionCuts(lc, ReconstructionOptions{}).shade(s, g, set, kernel, out.counts);
  out.grid_pixels = img.size();
  EvalScratch scratch;
  for (size_t p = 0; p < img.size(); ++p) {
    if (!g.valid[p]) continue;
    out.rc.push_back(img[p].luminance());
    out.lc.push_back(lc.shade(s, g.receivers[p], set, kernel, scratch, out.lc_counts).luminance());
  }
  return out;
}

}  // namespace

TEST(LightcutsReconstruction, SpacingOneIsLightcuts) {
  Scene s = cornell(12);
  VPLSet set = make_vpls(s, 1500, 2);
  Prepared prep(s, set);
  const PointVPLKernel& kernel = prep.kernel;
  const LightcutsEvaluator& lc = prep.lc;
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
  const AgainstLightcuts r = reconstruct_against_lightcuts(s, make_vpls(s, 3000, 6));
  const ReconstructionCounts& counts = r.counts;
  double worst = 0;
  size_t over_5 = 0;
  for (size_t i = 0; i < r.rc.size(); ++i) {
    const double e = std::abs(r.rc[i] - r.lc[i]);
    if (r.lc[i] > 1e-3) {
      worst = std::max(worst, e / r.lc[i]);
      if (e > 0.05 * r.lc[i]) ++over_5;
    }
  }
  const double lc_rays = double(r.lc_counts.shadow_rays) / double(counts.sample_count + counts.reconstructed_count);
  const double sample_rays = r.per_sample(counts.samples.shadow_rays);
  const double rc_rays = r.per_reconstructed(counts.reconstructed.shadow_rays);
  const double all_rays = double(counts.samples.shadow_rays + counts.reconstructed.shadow_rays) /
                          double(counts.sample_count + counts.reconstructed_count);
  const double sample_cut = r.per_sample(counts.samples.cut_size);
  const double rc_cut = r.per_reconstructed(counts.reconstructed.cut_size);
  const double discarded = r.per_reconstructed(counts.reconstructed.discarded_clusters);
  const double diff = r.mean_difference();
  std::printf("[ reconstruction cuts ] %zu samples, %zu reconstructed pixels: shadow rays per pixel %.1f (Lightcuts) -> "
              "%.1f (samples %.1f, reconstructed %.1f); cut %.1f (samples) / %.1f (reconstructed, %.1f clusters "
              "discarded); mean difference %.4f, worst %.3f, %zu pixels above 5%%\n",
              counts.sample_count, counts.reconstructed_count, lc_rays, all_rays, sample_rays, rc_rays, sample_cut,
              rc_cut, discarded, diff, worst, over_5);
  EXPECT_GT(counts.sample_count, 81u);  // the 9x9 grid, and more at the edges of walls and boxes
  EXPECT_LT(counts.sample_count, r.grid_pixels * 45 / 100);
  EXPECT_LT(rc_rays, 0.3 * sample_rays);
  EXPECT_LT(all_rays, 0.7 * lc_rays);
  EXPECT_LT(diff, 0.01);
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
  const AgainstLightcuts r = reconstruct_against_lightcuts(s, make_vpls(s, 20000, 4));
  const ReconstructionCounts& counts = r.counts;
  ASSERT_GT(counts.reconstructed_count, 0u);
  const double sample_cut = r.per_sample(counts.samples.cut_size);
  const double rc_cut = r.per_reconstructed(counts.reconstructed.cut_size);
  const double discarded = r.per_reconstructed(counts.reconstructed.discarded_clusters);
  std::printf("[ reconstruction cuts ] Sponza 96x54, 2x10^4 VPLs: %zu samples, %zu reconstructed; cut %.1f (samples) / "
              "%.1f (reconstructed), %.1f clusters discarded per pixel; mean difference to Lightcuts %.4f\n",
              counts.sample_count, counts.reconstructed_count, sample_cut, rc_cut, discarded, r.mean_difference());
  EXPECT_LT(rc_cut, 0.6 * sample_cut);
  EXPECT_GT(discarded, 10.0);
  EXPECT_EQ(counts.samples.discarded_clusters, 0u);  // samples run plain Lightcuts
  EXPECT_LT(r.mean_difference(), 0.02);
}

TEST(LightcutsReconstruction, FurtherSamplesPerPixelReuseTheFirstGridsSamples) {
  // A second, jittered grid (another anti-aliasing sample) shaded against the first grid's
  // samples needs far fewer full cuts than a reconstruction of its own, and still matches
  // Lightcuts at its own receivers.
  Scene s = cornell(64);
  const VPLSet set = make_vpls(s, 3000, 6);
  Prepared prep(s, set);
  const PointVPLKernel& kernel = prep.kernel;
  const LightcutsEvaluator& lc = prep.lc;
  ReconstructionCuts rc(lc, ReconstructionOptions{});
  const ReceiverGrid first = camera_grid(s), second = camera_grid(s, 7);
  ReconstructionPlan plan;
  ReconstructionCounts c_first, c_alone, c_again;
  rc.shade(s, first, set, kernel, c_first, nullptr, &plan);
  rc.shade(s, second, set, kernel, c_alone);
  const std::vector<RGB> img = rc.shade_again(s, second, plan, set, kernel, c_again);
  double diff = 0, total = 0;
  ShadeCounts lc_counts;
  EvalScratch scratch;
  size_t valid = 0;
  for (size_t p = 0; p < img.size(); ++p) {
    if (!second.valid[p]) continue;
    ++valid;
    const double ref = lc.shade(s, second.receivers[p], set, kernel, scratch, lc_counts).luminance();
    diff += std::abs(img[p].luminance() - ref);
    total += ref;
  }
  const double rays_again = double(c_again.samples.shadow_rays + c_again.reconstructed.shadow_rays) / double(valid);
  const double rays_lc = double(lc_counts.shadow_rays) / double(valid);
  std::printf("[ reconstruction cuts ] second grid: %zu full cuts reusing the first grid's samples (%zu with samples of "
              "its own); shadow rays per pixel %.1f (Lightcuts %.1f); mean difference %.4f\n",
              c_again.sample_count, c_alone.sample_count, rays_again, rays_lc, diff / total);
  EXPECT_EQ(c_again.sample_count + c_again.reconstructed_count, valid);
  EXPECT_LT(c_again.sample_count, c_alone.sample_count / 3);
  EXPECT_LT(rays_again, 0.5 * rays_lc);
  EXPECT_LT(diff / total, 0.01);
  // A plan of another size, or of another VPL set, is refused.
  Scene small = cornell(32);
  EXPECT_THROW(rc.shade_again(small, camera_grid(small), plan, set, kernel, c_again), Error);
  const VPLSet other = set;
  EXPECT_THROW(rc.shade_again(s, second, plan, other, kernel, c_again), Error);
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
  // The second sample per pixel reuses the first grid's samples (52% full cuts without that, 35% with).
  EXPECT_LT(s_rc.values["reconstruction_sample_fraction"], 0.45);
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
