// Whole-image evaluators (issue: matrix methods): MRCS (§6.3), LightSlice (§6.4) and
// importance caching (§6.6) against brute force (Eq. 8) on small Cornell boxes: exact with
// every VPL its own cluster, error falling with the cluster count, unbiasedness of importance
// caching with and without heavy occlusion, and the integrator wiring.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "core/image.h"
#include "core/parallel.h"
#include "integrators/many_light.h"
#include "lightcuts_test_util.h"
#include "manylight/evaluate/brute_force.h"
#include "manylight/evaluate/importance_caching.h"
#include "manylight/evaluate/lightslice.h"
#include "manylight/evaluate/matrix_clustering.h"
#include "manylight/evaluate/mrcs.h"
#include "manylight/kernel/point_vpl.h"
#include "manylight/pixel_receiver.h"
#include "render/render_loop.h"

using namespace ml;
using lightcuts_test::cornell;
using lightcuts_test::make_vpls;

namespace {

// One receiver per pixel centre, with its film position.
ImageReceivers image_receivers(const Scene& s) {
  ImageReceivers rec;
  rec.width = s.film.width;
  rec.height = s.film.height;
  for (int y = 0; y < s.film.height; ++y)
    for (int x = 0; x < s.film.width; ++x) {
      Receiver r;
      if (!pixel_centre_receiver(s, x, y, r)) continue;
      rec.receivers.push_back(r);
      rec.pixel.push_back(Vec2(float(x) + 0.5f, float(y) + 0.5f));
    }
  return rec;
}

std::vector<RGB> brute_force(const Scene& s, const ImageReceivers& rec, const VPLSet& set, const VPLKernel& k) {
  BruteForceEvaluator bf;
  EvalScratch scratch;
  std::vector<RGB> out;
  for (const Receiver& r : rec.receivers) {
    ShadeCounts c;
    out.push_back(bf.shade(s, r, set, k, scratch, c));
  }
  return out;
}

std::vector<RGB> shade(const MatrixEvaluator& e, const Scene& s, const ImageReceivers& rec, const VPLSet& set,
                       const VPLKernel& k, uint64_t seed, ShadeCounts* counts = nullptr) {
  std::vector<RGB> out;
  ShadeCounts c;
  RenderStats stats;
  e.shade_all(s, rec, set, k, seed, out, c, stats);
  if (counts) *counts = c;
  return out;
}

// Relative RMS error over receivers and channels, normalised by the reference's RMS.
double rel_rms(const std::vector<RGB>& a, const std::vector<RGB>& ref) {
  double e = 0, r = 0;
  for (size_t i = 0; i < a.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      double d = double(a[i][c]) - double(ref[i][c]);
      e += d * d;
      r += double(ref[i][c]) * double(ref[i][c]);
    }
  return std::sqrt(e / r);
}

double mean_lum(const std::vector<RGB>& a) {
  double s = 0;
  for (const RGB& v : a) s += v.luminance();
  return s / double(a.size());
}

void expect_equal(const std::vector<RGB>& a, const std::vector<RGB>& b, double rel) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i)
    for (int c = 0; c < 3; ++c)
      ASSERT_NEAR(a[i][c], b[i][c], rel * std::abs(b[i][c]) + 1e-7) << "receiver " << i << " channel " << c;
}

struct Fixture {
  Scene scene;
  VPLSet vpls;
  PointVPLKernel kernel{kInfinity, kInfinity};
  ImageReceivers rec;
  std::vector<RGB> ref;
  Fixture(int size, size_t n, uint64_t seed) : scene(cornell(size)) {
    vpls = make_vpls(scene, n, seed);
    kernel.prepare(scene, vpls);
    rec = image_receivers(scene);
    ref = brute_force(scene, rec, vpls, kernel);
  }
};

// The Cornell box with a shelf at y = 1.4 over all but the front strip z > 0.5, facing down:
// the light and the upper walls are above it, the camera (y = 1) sees below it. VPLs are
// generated with the shelf in place, so most receiver-VPL pairs are blocked by it.
Scene occluded_box(int size) {
  Scene s = load_scene(lightcuts_test::kBox);
  s.film.width = s.film.height = size;
  TriangleMesh shelf;
  shelf.name = "occluder";
  shelf.positions = {Vec3(-1.1f, 1.4f, -1.1f), Vec3(1.1f, 1.4f, -1.1f), Vec3(1.1f, 1.4f, 0.5f), Vec3(-1.1f, 1.4f, 0.5f)};
  shelf.indices = {0, 1, 2, 0, 2, 3};  // normal -y
  shelf.bsdf = s.meshes[0].bsdf;
  s.meshes.push_back(shelf);
  s.build();
  return s;
}

}  // namespace

TEST(MrcsClustering, PartitionsColumnsAndRefinementLowersCost) {
  Fixture f(12, 300, 3);
  PCG32 rng(1, 2);
  std::vector<uint32_t> rows = select_rows(f.rec, 40, rng);
  ShadeCounts c;
  ReducedMatrix R = compute_reduced_matrix(f.scene, f.rec.receivers, rows, f.vpls, f.kernel, c);
  ColumnClusterer cl(R, {});
  std::vector<Cluster> clusters = cl.sampling_clustering(20, rng);
  double before = 0;
  for (const Cluster& k : clusters) before += cl.cost(k);
  const size_t phase1 = clusters.size();
  cl.refine(clusters, 60, rng);
  EXPECT_EQ(clusters.size(), 60u);
  EXPECT_LE(phase1, 21u);
  double after = 0;
  std::vector<int> seen(f.vpls.size(), 0);
  for (const Cluster& k : clusters) {
    EXPECT_FALSE(k.empty());
    after += cl.cost(k);
    for (uint32_t j : k) ++seen[j];
  }
  for (size_t j = 0; j < seen.size(); ++j) EXPECT_EQ(seen[j], 1) << "column " << j;
  EXPECT_LT(after, 0.8 * before);
}

TEST(MrcsClustering, AllRowsGiveTheFullMatrix) {
  Fixture f(8, 200, 5);
  PCG32 rng(1, 2);
  std::vector<uint32_t> rows = select_rows(f.rec, f.rec.size() + 10, rng);
  ASSERT_EQ(rows.size(), f.rec.size());
  ShadeCounts c;
  ReducedMatrix R = compute_reduced_matrix(f.scene, f.rec.receivers, rows, f.vpls, f.kernel, c);
  ASSERT_EQ(R.rows, f.rec.size());
  ASSERT_EQ(R.cols, f.vpls.size());
  size_t nonzero = 0;
  for (size_t i = 0; i < R.rows; ++i)
    for (size_t j = 0; j < R.cols; ++j) {
      KernelEval e = f.kernel.eval_index(f.scene, f.rec.receivers[rows[i]], f.vpls, j);
      RGB m = e.valid() && !f.scene.accel().occluded(e.shadow) ? e.value : RGB(0.f);
      RGB got = R.entry(i, j);
      for (int ch = 0; ch < 3; ++ch) ASSERT_EQ(got[ch], m[ch]) << i << " " << j;
      nonzero += !m.is_black();
    }
  EXPECT_GT(nonzero, R.rows * R.cols / 10);
}

TEST(MrcsClustering, StratifiedRowsCoverTheImage) {
  Fixture f(16, 50, 5);
  PCG32 rng(7, 8);
  std::vector<uint32_t> rows = select_rows(f.rec, 16, rng);
  EXPECT_GE(rows.size(), 12u);
  EXPECT_LE(rows.size(), 16u);
  // One per 4x4-pixel cell: no two rows in one cell.
  std::vector<int> cell(16, 0);
  for (uint32_t i : rows) ++cell[size_t(f.rec.pixel[i].y / 4) * 4 + size_t(f.rec.pixel[i].x / 4)];
  for (int v : cell) EXPECT_LE(v, 1);
}

TEST(Mrcs, ClustersEqualToVplsIsBruteForce) {
  Fixture f(16, 500, 11);
  MrcsEvaluator e(MrcsOptions{64, int(f.vpls.size())});
  expect_equal(shade(e, f.scene, f.rec, f.vpls, f.kernel, 1), f.ref, 1e-4);
}

TEST(Mrcs, ErrorFallsAsClustersGrow) {
  Fixture f(16, 500, 13);
  double err[3] = {0, 0, 0};
  const int clusters[3] = {10, 60, 300};
  for (int k = 0; k < 3; ++k)
    for (uint64_t seed = 0; seed < 4; ++seed)
      err[k] += rel_rms(shade(MrcsEvaluator(MrcsOptions{64, clusters[k]}), f.scene, f.rec, f.vpls, f.kernel, seed),
                        f.ref) / 4;
  EXPECT_LT(err[1], err[0]);
  EXPECT_LT(err[2], 0.7 * err[1]);
  EXPECT_LT(err[2], 0.2);
}

TEST(Mrcs, SameSeedSameImageAndCounts) {
  Fixture f(12, 300, 17);
  MrcsEvaluator e(MrcsOptions{30, 50});
  ShadeCounts c1, c2;
  auto a = shade(e, f.scene, f.rec, f.vpls, f.kernel, 9, &c1);
  auto b = shade(e, f.scene, f.rec, f.vpls, f.kernel, 9, &c2);
  expect_equal(a, b, 0.0);
  EXPECT_EQ(c1.receivers, f.rec.size());
  // Shadow rays: at most rows x VPLs for R plus clusters per receiver.
  EXPECT_LE(c1.shadow_rays, 30 * f.vpls.size() + 50 * f.rec.size());
  EXPECT_EQ(c1.shadow_rays, c2.shadow_rays);
}

TEST(Mrcs, UnbiasedOverRepresentatives) {
  // Given any clustering, drawing representatives by norm is unbiased: the mean over seeds
  // approaches brute force even with few clusters.
  Fixture f(8, 200, 19);
  std::vector<RGB> mean(f.ref.size());
  const int seeds = 64;
  for (int s = 0; s < seeds; ++s) {
    auto img = shade(MrcsEvaluator(MrcsOptions{16, 20}), f.scene, f.rec, f.vpls, f.kernel, uint64_t(s));
    for (size_t i = 0; i < img.size(); ++i) mean[i] += img[i] / float(seeds);
  }
  EXPECT_NEAR(mean_lum(mean), mean_lum(f.ref), 0.03 * mean_lum(f.ref));
}

TEST(LightSlice, ClustersEqualToVplsIsBruteForce) {
  Fixture f(16, 500, 23);
  LightSliceEvaluator e(LightSliceOptions{16, int(f.vpls.size()), int(f.vpls.size()), 4});
  expect_equal(shade(e, f.scene, f.rec, f.vpls, f.kernel, 1), f.ref, 1e-4);
}

TEST(LightSlice, OneSliceIsMrcsWithOneRow) {
  // One slice and no refinement: MRCS's clustering of a single random row, drawn from the
  // same random stream, so the images are equal bit for bit, seed by seed.
  Fixture f(12, 300, 29);
  for (uint64_t s = 0; s < 4; ++s) {
    auto a = shade(LightSliceEvaluator(LightSliceOptions{1, 40, 40, 1}), f.scene, f.rec, f.vpls, f.kernel, s);
    auto b = shade(MrcsEvaluator(MrcsOptions{1, 40}), f.scene, f.rec, f.vpls, f.kernel, s);
    expect_equal(a, b, 0.0);
  }
  // And a different seed gives a different image (the comparison is not vacuous).
  auto c = shade(MrcsEvaluator(MrcsOptions{1, 40}), f.scene, f.rec, f.vpls, f.kernel, 100);
  auto d = shade(MrcsEvaluator(MrcsOptions{1, 40}), f.scene, f.rec, f.vpls, f.kernel, 101);
  EXPECT_GT(rel_rms(c, d), 1e-3);
}

TEST(LightSlice, LocalRefinementBeatsOneGlobalCut) {
  // The same global clusters; refining them per slice with local rows lowers the error.
  Fixture f(16, 500, 31);
  double global = 0, local = 0;
  for (uint64_t s = 0; s < 3; ++s) {
    global += rel_rms(shade(LightSliceEvaluator(LightSliceOptions{32, 40, 40, 4}), f.scene, f.rec, f.vpls, f.kernel, s),
                      f.ref);
    local += rel_rms(shade(LightSliceEvaluator(LightSliceOptions{32, 40, 120, 4}), f.scene, f.rec, f.vpls, f.kernel, s),
                     f.ref);
  }
  EXPECT_LT(local, 0.8 * global);
}

namespace {
void check_importance_caching_unbiased(const Scene& scene, size_t n_vpls, double occluded_min) {
  VPLSet vpls = make_vpls(scene, n_vpls, 37);
  PointVPLKernel kernel(kInfinity, kInfinity);
  kernel.prepare(scene, vpls);
  ImageReceivers rec = image_receivers(scene);
  std::vector<RGB> ref = brute_force(scene, rec, vpls, kernel);
  // How much of the matrix is invisible (the occluded scene must be mostly so).
  size_t valid = 0, blocked = 0;
  for (const Receiver& r : rec.receivers)
    for (size_t j = 0; j < vpls.size(); ++j) {
      KernelEval e = kernel.eval_index(scene, r, vpls, j);
      if (!e.valid()) continue;
      ++valid;
      blocked += scene.accel().occluded(e.shadow);
    }
  EXPECT_GE(double(blocked) / double(valid), occluded_min);

  ImportanceCachingEvaluator ic(ImportanceCachingOptions{16, 16, 3});
  std::vector<RGB> mean(ref.size());
  double single = 0;
  const int seeds = 200;
  for (int s = 0; s < seeds; ++s) {
    auto img = shade(ic, scene, rec, vpls, kernel, uint64_t(s) * 7919 + 1);
    single += rel_rms(img, ref) / seeds;
    for (size_t i = 0; i < img.size(); ++i) mean[i] += img[i] / float(seeds);
  }
  EXPECT_NEAR(mean_lum(mean), mean_lum(ref), 0.02 * mean_lum(ref));
  // Unbiased: averaging 200 independent estimates shrinks the error like 1/sqrt(200) ~ 0.07
  // (more for the heavy-tailed single errors; a bias would not shrink at all).
  EXPECT_LT(rel_rms(mean, ref), 0.25 * single);
}
}  // namespace

TEST(ImportanceCaching, ConvergesToBruteForce) { check_importance_caching_unbiased(cornell(12), 300, 0.0); }

TEST(ImportanceCaching, ConvergesToBruteForceWhenMostLightsAreOccluded) {
  check_importance_caching_unbiased(occluded_box(12), 300, 0.6);
}

TEST(ImportanceCaching, CachesBeatUniformSampling) {
  // With one cache per receiver (caches at every receiver) F is the receiver's own
  // contribution: the error must be well below what uniform sampling alone gives.
  Fixture f(8, 300, 41);
  double cached = 0, few = 0;
  for (uint64_t s = 0; s < 4; ++s) {
    cached += rel_rms(shade(ImportanceCachingEvaluator(ImportanceCachingOptions{64, 16, 1}), f.scene, f.rec, f.vpls,
                            f.kernel, s),
                      f.ref);
    few += rel_rms(shade(ImportanceCachingEvaluator(ImportanceCachingOptions{1, 16, 1}), f.scene, f.rec, f.vpls,
                         f.kernel, s),
                   f.ref);
  }
  EXPECT_LT(cached, 0.8 * few);
}

TEST(MatrixMethodsIntegrator, SameImageForAnyThreadCount) {
  Fixture f(12, 300, 43);
  const MrcsEvaluator mrcs(MrcsOptions{40, 60});
  const LightSliceEvaluator ls(LightSliceOptions{16, 30, 60, 4});
  const ImportanceCachingEvaluator ic(ImportanceCachingOptions{16, 8, 2});
  for (const MatrixEvaluator* e : std::initializer_list<const MatrixEvaluator*>{&mrcs, &ls, &ic}) {
    ShadeCounts c1, c2;
    set_thread_count(1);
    auto one = shade(*e, f.scene, f.rec, f.vpls, f.kernel, 3, &c1);
    set_thread_count(2);
    auto two = shade(*e, f.scene, f.rec, f.vpls, f.kernel, 3, &c2);
    set_thread_count(0);
    expect_equal(one, two, 0.0);
    EXPECT_EQ(c1.shadow_rays, c2.shadow_rays) << e->to_string();
    EXPECT_EQ(c1.bounded_luminance, c2.bounded_luminance) << e->to_string();
  }
}

TEST(MatrixMethodsIntegrator, MrcsWithEveryVplIsBruteForceIr) {
  Scene s = cornell(12);
  auto render = [&](const char* evaluator) {
    ParamSet p;
    p.set("vpls", "300", "test");
    p.set("direct", "vpl", "test");
    p.set("evaluator", evaluator, "test");
    if (std::string(evaluator) == "mrcs") p.set("clusters", "100000", "test");
    ManyLightIntegrator ir(p);
    RenderOptions opt;
    opt.spp = ir.total_spp(1, false);
    opt.seed = 5;
    RenderStats stats;
    Image img = render_scene(s, ir, opt, stats).image;
    if (std::string(evaluator) == "mrcs") {
      EXPECT_GT(stats.seconds.count("mrcs_clustering"), 0u);
    }
    return img;
  };
  Image a = render("mrcs"), b = render("brute");
  ASSERT_EQ(a.width, b.width);
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(a.at(x, y)[c], b.at(x, y)[c], 1e-4 * std::abs(b.at(x, y)[c]) + 1e-6);
}

TEST(MatrixMethodsIntegrator, MethodsRunAndRejectBadParameters) {
  Scene s = cornell(8);
  for (const char* name : {"mrcs", "lightslice", "importance-caching"}) {
    ParamSet p;
    p.set("vpls", "200", "test");
    auto integ = create_integrator(name, p);
    RenderOptions opt;
    opt.spp = integ->total_spp(1, false);
    RenderStats stats;
    Image img = render_scene(s, *integ, opt, stats).image;
    double sum = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) sum += img.at(x, y).luminance();
    EXPECT_GT(sum, 0.0) << name;
    EXPECT_GT(stats.shadow_rays.load(), 0u) << name;
  }
  ParamSet bad;
  bad.set("evaluator", "mrcs", "test");
  bad.set("rows", "0", "test");
  EXPECT_THROW(ManyLightIntegrator{bad}, Error);
  ParamSet bad2;
  bad2.set("evaluator", "lightslice", "test");
  bad2.set("clusters", "100", "test");
  bad2.set("refined", "50", "test");
  EXPECT_THROW(ManyLightIntegrator{bad2}, Error);
}
