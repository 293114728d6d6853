// The VPL singularity (§5 of the report): virtual spherical lights (§5.4) tend to the point
// kernel as r -> 0 and conserve each VPL's energy; bounded IR plus path-traced compensation
// (§5.1) converges to the Cycles reference where bounded IR alone is darker.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <utility>

#include "core/image.h"
#include "core/rng.h"
#include "image_test_util.h"
#include "integrators/many_light.h"
#include "io/loaders.h"
#include "manylight/kernel/point_vpl.h"
#include "manylight/kernel/vsl.h"
#include "render/render_loop.h"
#include "scene/bsdfs.h"

using namespace ml;

namespace {

const std::string kRefDir = std::string(MANYLIGHT_SHARED_DIR) + "/references/cornell-box/";

// A receiver on a surface with normal n, seen from direction `view` (toward the viewer).
Receiver make_receiver(const Scene& s, size_t bsdf, const Vec3& p, const Vec3& n, const Vec3& view) {
  SurfaceInteraction si;
  si.p = p;
  si.ng = n;
  si.shading = Frame::from_normal(n);
  si.bsdf = s.bsdfs[bsdf].get();
  Receiver r{si, si.to_local(normalize(view)), BSDFContext{si.uv, TransportMode::Radiance}};
  prepare_receiver(r);
  return r;
}

VPL make_vpl(const Vec3& p, const Vec3& n, const Vec3& incident, uint32_t bsdf, float flux) {
  VPL v;
  v.p = p;
  v.n_oct = encode_octahedral(normalize(n));
  v.wi_oct = encode_octahedral(normalize(incident));
  v.flux = RGB(flux);
  v.set_index_type(bsdf, VPLType::Surface);
  v.depth = 1;
  return v;
}

// Bsdf 0: diffuse 0.5; 1: diffuse 1 (f = 1/pi: contribution * pi is irradiance); 2: Phong.
Scene kernel_scene() {
  Scene s;
  s.bsdfs.push_back(make_diffuse(constant_texture(RGB(0.5f))));
  s.bsdfs.push_back(make_diffuse(constant_texture(RGB(1.f))));
  s.bsdfs.push_back(make_phong(constant_texture(RGB(0.3f)), constant_texture(RGB(0.5f)), 20.f));
  return s;
}

Image render_ir(const Scene& s, ParamSet p, uint64_t seed, RenderStats& stats) {
  ManyLightIntegrator ir(p);
  RenderOptions opt;
  opt.spp = ir.total_spp(1, false);
  opt.seed = seed;
  return render_scene(s, ir, opt, stats).image;
}

}  // namespace

TEST(Vsl, TinyRadiusEqualsThePointKernel) {
  Scene s = kernel_scene();
  PCG32 rng(7, 3);
  VPLSet set;
  // VPLs on a ceiling-like layer facing down, lit from below; receivers on the floor.
  for (int i = 0; i < 24; ++i) {
    Vec3 p(rng.next_float() * 2 - 1, 1.f + rng.next_float(), rng.next_float() * 2 - 1);
    Vec3 n(0.3f * (rng.next_float() - 0.5f), -1.f, 0.3f * (rng.next_float() - 0.5f));
    Vec3 inc(rng.next_float() - 0.5f, -1.f, rng.next_float() - 0.5f);
    set.vpls.push_back(make_vpl(p, n, inc, uint32_t(i % 3 == 2 ? 2 : 0), 1.f + float(i)));
  }
  VSLOptions o;
  o.radius = 1e-4f;
  VSLKernel vsl(o);
  PointVPLKernel point(kInfinity, kInfinity);
  vsl.prepare(s, set);
  point.prepare(s, set);
  int compared = 0;
  for (int k = 0; k < 16; ++k) {
    Vec3 p(rng.next_float() * 2 - 1, 0.f, rng.next_float() * 2 - 1);
    Vec3 n(0.2f * (rng.next_float() - 0.5f), 1.f, 0.2f * (rng.next_float() - 0.5f));
    Vec3 view(rng.next_float() - 0.5f, 1.f, rng.next_float() - 0.5f);
    Receiver r = make_receiver(s, size_t(k % 2 == 0 ? 0 : 2), p, normalize(n), view);
    for (size_t j = 0; j < set.size(); ++j) {
      KernelEval a = vsl.eval_index(s, r, set, j), b = point.eval_index(s, r, set, j);
      ASSERT_EQ(a.valid(), b.valid()) << k << " " << j;
      if (!b.valid()) continue;
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.value[c] / b.value[c], 1.0, 1e-3) << k << " " << j << " " << c;
      EXPECT_EQ(a.value.luminance(), a.unbounded.luminance());  // no bound on a VSL
      ++compared;
    }
  }
  EXPECT_GT(compared, 100);
}

TEST(Vsl, FixedRadiusConservesEnergyOverAPlane) {
  // One diffuse VSL of flux 1 and albedo 0.5 at height h above an infinite-ish floor: the
  // irradiance over the floor integrates to Φ ρ for the point VPL (∫ cos dω = π), and so it
  // must for the VSL: it moves energy around, never adds or removes it.
  Scene s = kernel_scene();
  const float h = 1.f;
  VPLSet set;
  set.vpls.push_back(make_vpl(Vec3(0, h, 0), Vec3(0, -1, 0), Vec3(0.3f, -1, 0.1f), 0, 1.f));
  PointVPLKernel point(kInfinity, kInfinity);
  point.prepare(s, set);
  auto integrate = [&](const VPLKernel& k, float& peak) {
    const float half = 12.f, step = 0.05f;
    const int n = int(2 * half / step);
    double sum = 0;
    peak = 0;
    for (int iy = 0; iy < n; ++iy)
      for (int ix = 0; ix < n; ++ix) {
        Vec3 p(-half + (float(ix) + 0.5f) * step, 0.f, -half + (float(iy) + 0.5f) * step);
        Receiver r = make_receiver(s, 1, p, Vec3(0, 1, 0), Vec3(0, 1, 0));
        KernelEval e = k.eval_index(s, r, set, 0);
        float E = e.value[0] * kPi;  // f_x = 1/pi
        peak = std::max(peak, E);
        sum += double(E) * step * step;
      }
    return sum;
  };
  float peak_point = 0;
  double e_point = integrate(point, peak_point);
  // The square [-12, 12]^2 misses the cos-weighted tail beyond it: about h^2 / (h^2 + 12^2).
  EXPECT_NEAR(e_point, 0.5 * (1.0 - 1.0 / 145.0), 0.01);
  for (float radius : {0.25f, 0.6f}) {
    VSLOptions o;
    o.radius = radius;
    o.samples = 16;
    VSLKernel vsl(o);
    vsl.prepare(s, set);
    float peak = 0;
    double e = integrate(vsl, peak);
    EXPECT_NEAR(e / e_point, 1.0, 0.02) << radius;
    // The energy is spread: the peak under the VSL is lower than the point VPL's.
    EXPECT_LT(peak, peak_point) << radius;
  }
}

TEST(Vsl, StaysFiniteNextToTheVpl) {
  // Where the point kernel's 1/d² explodes, the VSL is at most 2 Φ f_x f_y / r².
  Scene s = kernel_scene();
  VPLSet set;
  set.vpls.push_back(make_vpl(Vec3(0, 0.01f, 0), Vec3(0, -1, 0), Vec3(0, -1, 0.2f), 0, 1.f));
  VSLOptions o;
  o.radius = 0.1f;
  VSLKernel vsl(o);
  PointVPLKernel point(kInfinity, kInfinity);
  vsl.prepare(s, set);
  point.prepare(s, set);
  for (float x : {0.f, 0.005f}) {
    Receiver r = make_receiver(s, 1, Vec3(x, 0, 0), Vec3(0, 1, 0), Vec3(0, 1, 0));
    float v = vsl.eval_index(s, r, set, 0).value[0], pv = point.eval_index(s, r, set, 0).value[0];
    float fx = 1.f / kPi, fy = 0.5f / kPi;
    EXPECT_LE(v, 2.f * fx * fy / (0.1f * 0.1f) * 1.0001f) << x;
    EXPECT_GT(v, 0.f) << x;
    EXPECT_GT(pv, 10.f * v) << x;
  }
}

TEST(Vsl, DensityRadiusIsTheKthNeighbourDistance) {
  PCG32 rng(11, 5);
  std::vector<Vec3> pts;
  for (int i = 0; i < 300; ++i) pts.push_back(Vec3(rng.next_float(), rng.next_float(), rng.next_float() * 0.1f));
  pts.push_back(pts[5]);  // a duplicate: distance 0 to its twin, still a neighbour
  for (int k : {1, 3, 10}) {
    std::vector<float> d = kth_nearest_distances(pts, k);
    ASSERT_EQ(d.size(), pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      std::vector<float> all;
      for (size_t j = 0; j < pts.size(); ++j)
        if (j != i) all.push_back(length(pts[j] - pts[i]));
      std::nth_element(all.begin(), all.begin() + (k - 1), all.end());
      EXPECT_NEAR(d[i], all[size_t(k - 1)], 1e-6f) << k << " " << i;
    }
  }
  // Through the kernel: radius = factor * k-th distance, for surface VPLs only.
  Scene s = kernel_scene();
  VPLSet set;
  for (size_t i = 0; i < 50; ++i) set.vpls.push_back(make_vpl(pts[i], Vec3(0, 0, 1), Vec3(0, 0, 1), 0, 1.f));
  VSLOptions o;
  o.k = 4;
  o.k_factor = 2.f;
  o.max_radius = 0.f;  // uncapped
  VSLKernel vsl(o);
  vsl.prepare(s, set);
  std::vector<Vec3> first(pts.begin(), pts.begin() + 50);
  std::vector<float> d = kth_nearest_distances(first, 4);
  for (size_t i = 0; i < 50; ++i) EXPECT_FLOAT_EQ(vsl.radii()[i], 2.f * d[i]);
  // The cap (a fraction of the scene radius) bounds the radii of sparse sets.
  const float median_r = [&] {
    std::vector<float> r(vsl.radii().begin(), vsl.radii().end());
    std::nth_element(r.begin(), r.begin() + 25, r.end());
    return r[25];
  }();
  Scene box = load_scene(std::string(MANYLIGHT_SHARED_DIR) + "/references/cornell-box/scene.xml");
  box.build();
  ASSERT_GT(box.bounding_radius(), 0.f);
  o.max_radius = median_r / box.bounding_radius();
  VSLKernel capped(o);
  capped.prepare(box, set);
  size_t hit = 0;
  for (size_t i = 0; i < 50; ++i) {
    EXPECT_NEAR(capped.radii()[i], std::min(2.f * d[i], o.max_radius * box.bounding_radius()), 1e-6f);
    hit += capped.radii()[i] < vsl.radii()[i];
  }
  EXPECT_GT(hit, 10u);
  VSLOptions bad;
  bad.max_radius = -1.f;
  EXPECT_THROW(VSLKernel{bad}, Error);
}

namespace {

ParamSet params(std::initializer_list<std::pair<const char*, const char*>> kv) {
  ParamSet p;
  for (const auto& [k, v] : kv) p.set(k, v, "test");
  return p;
}

}  // namespace

TEST(Vsl, IrReadsItsParameters) {
  // Every singularity parameter given is read (none reported as unused).
  ParamSet p = params({{"singularity", "vsl"}, {"vsl_radius", "0.1"}, {"vsl_samples", "8"}});
  ManyLightIntegrator a(p);
  EXPECT_TRUE(p.unused().empty()) << p.unused().front();
  ParamSet q = params({{"singularity", "compensate"}, {"clamp", "1"}, {"compensation_depth", "3"}});
  ManyLightIntegrator b(q);
  EXPECT_TRUE(q.unused().empty()) << q.unused().front();
}

TEST(Vsl, IrOptionsAreChecked) {
  ParamSet p = params({{"singularity", "vsl"}, {"evaluator", "lightcuts"}});  // sphere bounds in the light tree
  EXPECT_NO_THROW(ManyLightIntegrator{p});
  ParamSet q = params({{"singularity", "vsl"}, {"clamp", "5"}});
  EXPECT_THROW(ManyLightIntegrator{q}, Error);
  ParamSet r = params({{"singularity", "compensate"}});  // no bound
  EXPECT_THROW(ManyLightIntegrator{r}, Error);
  ParamSet t = params({{"singularity", "blur"}});
  EXPECT_THROW(ManyLightIntegrator{t}, Error);
  // Whole-image evaluators shade no single receiver.
  ParamSet u = params({{"singularity", "compensate"}, {"clamp", "1"}, {"evaluator", "mrcs"}});
  EXPECT_THROW(ManyLightIntegrator{u}, Error);
  ParamSet v = params({{"singularity", "vsl"}, {"vsl_samples", "0"}});
  EXPECT_THROW(ManyLightIntegrator{v}, Error);
}

TEST(Vsl, IrWithVslsRendersTheCornellBoxEnergy) {
  // VSLs only move light around: the mean of the image stays that of the reference.
  Image ref = test::box_downsample(read_image(kRefDir + "reference.exr"), 16);
  Scene s = load_scene(kRefDir + "scene.xml");
  s.film.width = s.film.height = 16;
  s.build();
  ParamSet p;
  p.set("vpls", "256", "test");
  p.set("passes", "32", "test");
  p.set("singularity", "vsl", "test");
  RenderStats st;
  Image img = render_ir(s, p, 5, st);
  RGB m = test::masked_mean(img, ref, 0.8f), mr = test::masked_mean(ref, ref, 0.8f);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[c] / mr[c], 1.0, 0.05) << c;
}

TEST(Compensation, BoundedPlusCompensationConvergesToTheReference) {
  Image ref = test::box_downsample(read_image(kRefDir + "reference.exr"), 16);
  Scene s = load_scene(kRefDir + "scene.xml");
  s.film.width = s.film.height = 16;
  s.build();
  RGB mr = test::masked_mean(ref, ref, 0.8f);
  auto params = [](int passes, bool compensate) {
    // b = 1: G is bounded wherever VPL and receiver are closer than 1 (half the box).
    ParamSet p;
    p.set("vpls", "256", "test");
    p.set("passes", std::to_string(passes), "test");
    p.set("clamp", "1", "test");
    if (compensate) p.set("singularity", "compensate", "test");
    return p;
  };
  RenderStats sb;
  Image bounded = render_ir(s, params(64, false), 11, sb);
  RGB mb = test::masked_mean(bounded, ref, 0.8f);
  // §5: bounding loses energy in the mean.
  EXPECT_LT(mb.luminance() / mr.luminance(), 0.96);
  EXPECT_EQ(sb.seconds.count("compensation"), 0u);

  double err[3];
  const int passes[3] = {4, 16, 64};
  Image last;
  double comp_seconds = 0, shading_seconds = 0;
  size_t comp_entries = 0;
  for (int i = 0; i < 3; ++i) {
    RenderStats sc;
    last = render_ir(s, params(passes[i], true), 11, sc);
    err[i] = compare_images(last, ref).rel_mse;
    comp_entries = sc.seconds.count("compensation");
    comp_seconds = comp_entries ? sc.seconds["compensation"] : 0.0;
    shading_seconds = sc.seconds["shading"];
  }
  EXPECT_LT(err[2], err[0] * 0.5) << err[0] << " " << err[1] << " " << err[2];
  // The bias is gone: with as many passes, compensated is much closer than bounded.
  double err_bounded = compare_images(bounded, ref).rel_mse;
  EXPECT_LT(err[2], err_bounded * 0.5) << err[2] << " " << err_bounded;
  RGB m = test::masked_mean(last, ref, 0.8f);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[c] / mr[c], 1.0, 0.03) << c;
  EXPECT_EQ(comp_entries, 1u);
  EXPECT_GT(comp_seconds, 0.0);
  EXPECT_GT(shading_seconds, 0.0);
}

TEST(Compensation, DirectLightAsVplsIsCompensatedToo) {
  // direct=vpl: the emitter's oriented VPLs are bounded as well, so the compensation paths
  // also carry the emission they hit (path_compensation.h).
  Image ref = test::box_downsample(read_image(kRefDir + "reference.exr"), 16);
  Scene s = load_scene(kRefDir + "scene.xml");
  s.film.width = s.film.height = 16;
  s.build();
  RGB mr = test::masked_mean(ref, ref, 0.8f);
  auto render = [&](bool compensate) {
    ParamSet p;
    p.set("vpls", "256", "test");
    p.set("passes", "48", "test");
    p.set("clamp", "1", "test");
    p.set("direct", "vpl", "test");
    if (compensate) p.set("singularity", "compensate", "test");
    RenderStats st;
    return render_ir(s, p, 17, st);
  };
  RGB mb = test::masked_mean(render(false), ref, 0.8f), mc = test::masked_mean(render(true), ref, 0.8f);
  EXPECT_LT(mb.luminance() / mr.luminance(), 0.95);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(mc[c] / mr[c], 1.0, 0.03) << c;
}
