// Whole-image bias compensation of the VPL singularity: screen-space compensation (§5.2,
// Novák et al. 2011) and local VPLs (§5.3, Davidovič et al. 2010). On the Cornell box each
// brings back energy the bound G_b = min(G, b) removed: the mean moves from bounded IR's toward
// the Cycles reference and the error near the box's edges and corners falls; with no bound
// each adds exactly nothing; both are deterministic for any thread count. On an open corner
// (a wall meeting a floor, no occluders) the screen-space gather and the mean of local-VPL
// estimates match f_x ∫ max(G - b, 0) L dA by quadrature.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/image.h"
#include "core/parallel.h"
#include "image_test_util.h"
#include "integrators/many_light.h"
#include "io/loaders.h"
#include "manylight/compensate/local_vpls.h"
#include "manylight/compensate/screen_space.h"
#include "render/render_loop.h"
#include "scene/bsdfs.h"

using namespace ml;

namespace {

const std::string kRefDir = std::string(MANYLIGHT_SHARED_DIR) + "/references/cornell-box/";
constexpr int kSize = 32;

Scene small_box() {
  Scene s = load_scene(kRefDir + "scene.xml");
  s.film.width = s.film.height = kSize;
  s.build();
  return s;
}

const Image& reference() {
  static const Image ref = test::box_downsample(read_image(kRefDir + "reference.exr"), 256 / kSize);
  return ref;
}

Image render(const Scene& s, const char* clamp, const char* singularity, RenderStats& st,
             const char* extra_key = nullptr, const char* extra_value = nullptr) {
  ParamSet p;
  p.set("vpls", "1000", "test");
  p.set("passes", "6", "test");
  p.set("clamp", clamp, "test");
  if (singularity) p.set("singularity", singularity, "test");
  if (extra_key) p.set(extra_key, extra_value, "test");
  ManyLightIntegrator ir(p);
  EXPECT_TRUE(p.unused().empty());
  RenderOptions opt;
  opt.spp = ir.total_spp(1, false);
  opt.seed = 7;
  return render_scene(s, ir, opt, st).image;
}

// Pixels of the box near an edge where two walls meet (as BoundingDarkensCornersNotOpenWalls
// in test_instant_radiosity.cpp), excluding the light and pixels that see no wall.
std::vector<size_t> corner_pixels(const Scene& s) {
  std::vector<size_t> out;
  const Image& ref = reference();
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      Ray ray = s.camera.generate_ray(Vec2(x + 0.5f, y + 0.5f), Vec2(0.5f, 0.5f));
      SurfaceInteraction si;
      if (!s.intersect(ray, si) || si.light >= 0 || ref.at(x, y).luminance() > 0.8f) continue;
      float walls[4] = {1.f - std::abs(si.p.x), si.p.y, 2.f - si.p.y, si.p.z + 1.f};
      std::sort(walls, walls + 4);
      if (walls[1] < 0.12f) out.push_back(size_t(y) * kSize + size_t(x));
    }
  return out;
}

double rel_mse(const Image& img, const std::vector<size_t>& pixels) {
  const Image& ref = reference();
  double e = 0;
  for (size_t k : pixels) {
    RGB d = img.pixels[k] - ref.pixels[k], r = ref.pixels[k];
    for (int c = 0; c < 3; ++c) e += double(d[c]) * d[c] / (double(r[c]) * r[c] + 0.01);
  }
  return e / (3.0 * double(pixels.size()));
}

std::vector<size_t> all_pixels_below(float lum) {
  std::vector<size_t> out;
  for (size_t k = 0; k < reference().pixels.size(); ++k)
    if (reference().pixels[k].luminance() < lum) out.push_back(k);
  return out;
}

// The compensated image against bounded IR: brighter on average but not above the reference,
// closer to the reference's mean, and better near the edges. Returns (corner, all) relMSE.
void expect_restores_energy(const char* singularity, double* figures) {
  Scene s = small_box();
  RenderStats sb, sc;
  Image bounded = render(s, "5", nullptr, sb);
  Image comp = render(s, "5", singularity, sc);
  const Image& ref = reference();
  ASSERT_GT(sb.values["bounding_removed_fraction"], 0.02);
  double mb = test::masked_mean(bounded, ref, 0.8f).luminance(), mc = test::masked_mean(comp, ref, 0.8f).luminance(),
         mr = test::masked_mean(ref, ref, 0.8f).luminance();
  EXPECT_GT(mc, mb * 1.005) << singularity;
  EXPECT_LT(std::abs(mc - mr), std::abs(mb - mr)) << singularity << " bounded " << mb << " comp " << mc << " ref " << mr;
  std::vector<size_t> corners = corner_pixels(s), all = all_pixels_below(0.8f);
  ASSERT_GT(corners.size(), 30u);
  double eb = rel_mse(bounded, corners), ec = rel_mse(comp, corners);
  double ab = rel_mse(bounded, all), ac = rel_mse(comp, all);
  EXPECT_LT(ec, 0.8 * eb) << singularity << ": corner relMSE " << ec << " vs bounded " << eb;
  EXPECT_LT(ac, ab) << singularity << ": relMSE " << ac << " vs bounded " << ab;
  figures[0] = eb;
  figures[1] = ec;
  figures[2] = ab;
  figures[3] = ac;
  std::printf("[%s] mean: bounded %.4f comp %.4f ref %.4f; corner relMSE %.4f -> %.4f; all %.4f -> %.4f\n",
              singularity, mb, mc, mr, eb, ec, ab, ac);
}

void expect_adds_nothing_without_bound(const char* singularity) {
  Scene s = small_box();
  RenderStats sa, sb;
  Image plain = render(s, "none", nullptr, sa);
  Image comp = render(s, "none", singularity, sb);
  ASSERT_EQ(plain.pixels.size(), comp.pixels.size());
  for (size_t k = 0; k < plain.pixels.size(); ++k)
    for (int c = 0; c < 3; ++c) ASSERT_EQ(plain.pixels[k][c], comp.pixels[k][c]) << singularity << " pixel " << k;
}

}  // namespace

TEST(ScreenSpace, OneGatherMatchesTheResidualTermInClosedForm) {
  // Pixel 0: a receiver on a diffuse floor (albedo 0.5) at the origin, normal +y. Pixel 1: a
  // screen point 0.2 above it, facing down, of area A and radiance L. G = 1/(0.04 + A/pi); with
  // b = 5, C_1 = f (G - b) A L; one iteration. Pixel 2 is too far (G <= b): nothing.
  Scene s;
  s.bsdfs.push_back(make_diffuse(constant_texture(RGB(0.5f))));
  SurfaceInteraction si;
  si.p = Vec3(0, 0, 0);
  si.ng = Vec3(0, 1, 0);
  si.shading = Frame::from_normal(si.ng);
  si.bsdf = s.bsdfs[0].get();
  Receiver r{si, si.to_local(Vec3(0, 1, 0)), BSDFContext{}};
  prepare_receiver(r);
  std::vector<const Receiver*> rec = {&r, nullptr, nullptr, nullptr};
  std::vector<ScreenPoint> pts(4);
  pts[1] = ScreenPoint{Vec3(0, 0.2f, 0), Vec3(0, -1, 0), 1e-3f, RGB(2.f, 1.f, 0.5f)};
  pts[2] = ScreenPoint{Vec3(0, 0.5f, 3.f), Vec3(0, -1, 0), 1.f, RGB(100.f)};
  ScreenSpaceOptions o;
  o.g_bound = 5.f;
  o.iterations = 1;
  ScreenSpaceCounts counts;
  std::vector<RGB> c = screen_space_compensation(rec, pts, 2, 2, o, counts);
  const float g = 1.f / (0.04f + 1e-3f * kInvPi);  // the point-to-disk geometry term
  RGB expected = RGB(2.f, 1.f, 0.5f) * (0.5f * kInvPi * (g - 5.f) * 1e-3f);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[0][k], expected[k], 1e-4f * expected[k]) << k;
  EXPECT_TRUE(c[1].is_black());
  EXPECT_EQ(counts.pair_evals, 1u);  // pixel 2 is culled by the 1/sqrt(b) radius
  // Infinite bound: nothing to gather.
  o.g_bound = kInfinity;
  for (const RGB& v : screen_space_compensation(rec, pts, 2, 2, o, counts)) EXPECT_TRUE(v.is_black());
}

TEST(ScreenSpace, PixelAreaIsFootprintOverCosine) {
  // omega d^2 / |cos|: 4 m away, facing the eye at 60 degrees.
  float a = screen_pixel_area(Vec3(0, 0, 0), Vec3(0, 0, 4), normalize(Vec3(0, std::sqrt(3.f), -1)), 1e-4f);
  EXPECT_NEAR(a, 1e-4f * 16.f / 0.5f, 1e-6f);
}

TEST(ScreenSpace, RestoresEnergyBoundingRemoved) {
  double f[4];
  expect_restores_energy("screen-space", f);
}

TEST(ScreenSpace, AddsNothingWithoutBound) { expect_adds_nothing_without_bound("screen-space"); }

TEST(ScreenSpace, SecondIterationAddsLessThanTheFirst) {
  // T_r is a contraction here: the series' second term is smaller than the first.
  Scene s = small_box();
  RenderStats s0, s1, s2;
  double m0 = test::masked_mean(render(s, "5", nullptr, s0), reference(), 0.8f).luminance();
  double m1 = test::masked_mean(render(s, "5", "screen-space", s1, "ss_iterations", "1"), reference(), 0.8f).luminance();
  double m2 = test::masked_mean(render(s, "5", "screen-space", s2, "ss_iterations", "2"), reference(), 0.8f).luminance();
  EXPECT_GT(m1, m0);
  EXPECT_GT(m2, m1);
  EXPECT_LT(m2 - m1, m1 - m0);
  EXPECT_GT(s2.values["ss_pair_evals"], 0.0);
}

TEST(LocalVpls, RestoresEnergyBoundingRemoved) {
  double f[4];
  expect_restores_energy("local", f);
}

TEST(LocalVpls, AddsNothingWithoutBound) { expect_adds_nothing_without_bound("local"); }

TEST(LocalVpls, BadParametersAreErrors) {
  auto make = [](std::vector<std::pair<const char*, const char*>> kv) {
    ParamSet p;
    for (auto& [k, v] : kv) p.set(k, v, "test");
    return ManyLightIntegrator(p);
  };
  EXPECT_THROW(make({{"singularity", "local"}, {"local_vpls", "0"}}), Error);
  EXPECT_THROW(make({{"singularity", "local"}, {"local_tile", "0"}}), Error);
  EXPECT_THROW(make({{"singularity", "local"}, {"evaluator", "mrcs"}}), Error);
  EXPECT_THROW(make({{"singularity", "screen-space"}, {"ss_iterations", "0"}}), Error);
  EXPECT_THROW(make({{"singularity", "screen-space"}, {"max_depth", "3"}}), Error);
  EXPECT_THROW(make({{"singularity", "screen-space"}, {"evaluator", "lightcuts"}, {"reconstruction", "4"}}), Error);
  EXPECT_NO_THROW(make({{"singularity", "local"}, {"clamp", "5"}, {"local_tile", "4"}}));
}

TEST(LocalVpls, BothMethodsGiveTheSameImageForAnyThreadCount) {
  Scene s = small_box();
  for (const char* m : {"local", "screen-space"}) {
    RenderStats a, b;
    set_thread_count(1);
    Image one = render(s, "5", m, a);
    set_thread_count(2);
    Image two = render(s, "5", m, b);
    set_thread_count(0);
    for (size_t k = 0; k < one.pixels.size(); ++k)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(one.pixels[k][c], two.pixels[k][c]) << m << " pixel " << k;
  }
}

// What the open corners below must restore at a floor receiver x: f_x ∫_wall max(G - b, 0) dA
// for the wall [-1, 1] x [0, 2] in z = 0 and f_x = 0.5 / π, by midpoint quadrature (d >= 0.05
// keeps G smooth at its step).
namespace {
double open_corner_residual(const Vec3& x, double b) {
  const int n = 1000;
  double sum = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      double u = -1.0 + 2.0 * (i + 0.5) / n, v = 2.0 * (j + 0.5) / n;
      double d2 = (u - x.x) * (u - x.x) + v * v + double(x.z) * x.z;
      double g = v * x.z / (d2 * d2);
      if (g > b) sum += (g - b) * (2.0 / n) * (2.0 / n);
    }
  return 0.5 / kPi * sum;
}
}  // namespace

TEST(LocalVpls, EstimatorIsUnbiasedForTheResidualOfAnOpenCorner) {
  // A diffuse wall z = 0 (x in [-1, 1], y in [0, 2]) meets a diffuse floor y = 0 (z in [0, 2]).
  // The wall sends radiance 1; a 4x4 tile of receivers on the floor near the edge. The exact
  // residual at x is f_x ∫_wall max(G - b, 0) dA (no occluders: the no-visibility assumption
  // holds), by fine quadrature; the mean of many local-VPL estimates must match it.
  Scene s;
  s.bsdfs.push_back(make_diffuse(constant_texture(RGB(0.5f))));
  TriangleMesh wall, floor;
  wall.name = "wall";
  wall.positions = {Vec3(-1, 0, 0), Vec3(1, 0, 0), Vec3(1, 2, 0), Vec3(-1, 2, 0)};
  wall.indices = {0, 1, 2, 0, 2, 3};
  wall.bsdf = 0;
  floor.name = "floor";
  floor.positions = {Vec3(-1, 0, 0), Vec3(1, 0, 0), Vec3(1, 0, 2), Vec3(-1, 0, 2)};
  floor.indices = {0, 2, 1, 0, 3, 2};
  floor.bsdf = 0;
  s.meshes = {wall, floor};
  s.film.width = s.film.height = 4;
  s.camera.world_from_camera = Transform::lookat(Vec3(0, 1, 4), Vec3(0, 0, 0), Vec3(0, 1, 0));
  s.build();
  const float b = 2.f;
  std::vector<Receiver> rec(16);
  std::vector<const Receiver*> ptr(16);
  for (int k = 0; k < 16; ++k) {
    SurfaceInteraction si;
    si.p = Vec3(-0.15f + 0.1f * float(k % 4), 0.f, 0.05f + 0.05f * float(k / 4));
    si.ng = Vec3(0, 1, 0);
    si.shading = Frame::from_normal(si.ng);
    si.bsdf = s.bsdfs[0].get();
    rec[size_t(k)] = Receiver{si, Vec3(0, 0, 1), BSDFContext{}};
    prepare_receiver(rec[size_t(k)]);
    ptr[size_t(k)] = &rec[size_t(k)];
  }
  LocalVplOptions o;
  o.g_bound = b;
  o.tile = 4;
  o.local_vpls = 256;
  auto source = [](const SurfaceInteraction& si, const Vec3&, Sampler&, LocalCounts&) {
    return std::abs(si.p.z) < 1e-4f ? RGB(1.f) : RGB(0.f);
  };
  std::vector<double> mean(16, 0.0);
  const int runs = 100;
  RenderStats stats;
  LocalVplCounts counts;
  for (int run = 0; run < runs; ++run) {
    std::vector<RGB> c = local_vpl_compensation(s, ptr, 4, 4, o, uint64_t(run), source, counts, stats);
    for (int k = 0; k < 16; ++k) mean[size_t(k)] += double(c[size_t(k)].g) / runs;
  }
  EXPECT_GT(counts.contributions, 0u);
  for (int k : {0, 5, 10, 15}) {
    const Vec3 x = rec[size_t(k)].si.p;
    const double expected = open_corner_residual(x, b);
    ASSERT_GT(expected, 0.01) << k;
    EXPECT_NEAR(mean[size_t(k)], expected, 0.06 * expected) << "receiver " << k;
  }
}

TEST(ScreenSpace, GatherMatchesTheResidualOfAnOpenCorner) {
  // The corner of LocalVpls.EstimatorIsUnbiasedForTheResidualOfAnOpenCorner in screen space: a
  // 40 x 40 grid of "pixels" tiles the wall (footprints 0.05 x 0.05, radiance 1), and a 41st
  // row holds receivers on the floor (not sources). One application of T_r must match
  // f_x ∫_wall max(G - b, 0) dA.
  Scene s;
  s.bsdfs.push_back(make_diffuse(constant_texture(RGB(0.5f))));
  const int g = 40;
  const float step = 2.f / float(g), b = 2.f;
  std::vector<ScreenPoint> pts(size_t(g) * size_t(g + 1));
  for (int j = 0; j < g; ++j)
    for (int i = 0; i < g; ++i) {
      ScreenPoint& p = pts[size_t(j) * size_t(g) + size_t(i)];
      p.p = Vec3(-1.f + step * (float(i) + 0.5f), step * (float(j) + 0.5f), 0.f);
      p.n = Vec3(0, 0, 1);
      p.area = step * step;
      p.source = RGB(1.f);
      p.e1 = Vec3(step, 0, 0);
      p.e2 = Vec3(0, step, 0);
    }
  std::vector<Receiver> rec(4);
  std::vector<const Receiver*> ptr(pts.size(), nullptr);
  for (int k = 0; k < 4; ++k) {
    SurfaceInteraction si;
    si.p = Vec3(0.013f, 0.f, 0.05f + 0.05f * float(k));
    si.ng = Vec3(0, 1, 0);
    si.shading = Frame::from_normal(si.ng);
    si.bsdf = s.bsdfs[0].get();
    rec[size_t(k)] = Receiver{si, Vec3(0, 0, 1), BSDFContext{}};
    prepare_receiver(rec[size_t(k)]);
    ptr[size_t(g) * size_t(g) + size_t(k)] = &rec[size_t(k)];
  }
  ScreenSpaceOptions o;
  o.g_bound = b;
  o.iterations = 1;
  ScreenSpaceCounts counts;
  std::vector<RGB> c = screen_space_compensation(ptr, pts, g, g + 1, o, counts);
  EXPECT_GT(counts.group_evals, 0u);  // the far part of the wall is gathered by groups
  for (int k = 0; k < 4; ++k) {
    const Vec3 x = rec[size_t(k)].si.p;
    const double expected = open_corner_residual(x, b);
    EXPECT_NEAR(c[size_t(g) * size_t(g) + size_t(k)].g, expected, 0.05 * expected) << "receiver " << k;
  }
}

TEST(LocalVpls, BothMethodsRestoreBoundedDirectLightAsVpls) {
  // direct=vpl: direct light goes through bounded oriented VPLs too, so the source of T_r is
  // Le + B and the compensation also restores light bounded next to the emitter.
  Scene s = small_box();
  const Image& ref = reference();
  RenderStats st;
  double mb = test::masked_mean(render(s, "5", nullptr, st, "direct", "vpl"), ref, 0.8f).luminance();
  double mr = test::masked_mean(ref, ref, 0.8f).luminance();
  for (const char* m : {"local", "screen-space"}) {
    RenderStats sc;
    double mc = test::masked_mean(render(s, "5", m, sc, "direct", "vpl"), ref, 0.8f).luminance();
    EXPECT_GT(mc, mb * 1.005) << m;
    EXPECT_LT(std::abs(mc - mr), std::abs(mb - mr)) << m << " bounded " << mb << " comp " << mc << " ref " << mr;
  }
}
