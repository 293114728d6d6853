// Participating media (§3): Henyey-Greenstein sampling (chi-square), the transmittance
// estimators against exp(-optical depth), the .vol grid reader, and closed-form answers of the
// volumetric path in a slab of medium.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "chi2.h"
#include "integrators/path_tracer.h"
#include "io/shapes.h"
#include "render/transmittance.h"
#include "scene/bsdfs.h"
#include "scene/lights.h"
#include "scene/media/grid_medium.h"
#include "scene/scene.h"
#include "scene/texture.h"

using namespace ml;

namespace {

// A smooth 5^3 density grid over [-1, 1]^3 (values 0.2 to ~2.2).
GridVolume test_grid() {
  const int n = 5;
  std::vector<float> v;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) v.push_back(0.2f + 0.5f * float((x * 7 + y * 3 + z * 5) % 5));
  Transform unit_to_box = Transform::translate(Vec3(-1.f)) * Transform::scale(Vec3(2.f));
  return GridVolume(n, n, n, 1, v, unit_to_box, true);
}

// Optical depth along ray(t), t in [0, tmax), by the midpoint rule in double precision.
RGB optical_depth(const Medium& m, const Ray& ray, float tmax) {
  const int steps = 20000;
  double acc[3] = {0, 0, 0};
  for (int i = 0; i < steps; ++i) {
    RGB s = m.at(ray.at(tmax * (float(i) + 0.5f) / float(steps))).sigma_t();
    for (int c = 0; c < 3; ++c) acc[c] += double(s[c]) * tmax / steps;
  }
  return RGB(float(acc[0]), float(acc[1]), float(acc[2]));
}

// Mean and standard error of an estimator per channel over n samples.
template <typename F>
void expect_unbiased(F&& estimate, const RGB& truth, int n, const char* what) {
  double sum[3] = {0, 0, 0}, sq[3] = {0, 0, 0};
  for (int i = 0; i < n; ++i) {
    Sampler sampler(7, uint64_t(i));
    RGB e = estimate(sampler);
    for (int c = 0; c < 3; ++c) {
      sum[c] += e[c];
      sq[c] += double(e[c]) * e[c];
    }
  }
  for (int c = 0; c < 3; ++c) {
    double mean = sum[c] / n, var = sq[c] / n - mean * mean, se = std::sqrt(std::max(var, 0.0) / n);
    EXPECT_NEAR(mean, truth[c], 4.0 * se + 1e-4) << what << " channel " << c << " (standard error " << se << ")";
  }
}

}  // namespace

TEST(Media, HenyeyGreensteinSamplingChiSquare) {
  const float gs[] = {0.f, 0.5f, -0.7f, 0.9f};
  for (float g : gs) {
    PhaseFunction f(g);
    const Vec3 d_in = normalize(Vec3(0.3f, -0.2f, 0.9f));
    chi2::Options opt;
    opt.num_tests = 4;
    opt.sample_count = 300000;
    chi2::Result r = chi2::run(
        [&](PCG32& rng) -> std::optional<Vec3> {
          PhaseSample s = f.sample(d_in, {rng.next_float(), rng.next_float()});
          if (!s.valid() || std::abs(s.p - f.p(d_in, s.d_out)) > 1e-3f * s.p) return std::nullopt;
          return s.d_out;
        },
        [&](const Vec3& w) { return double(f.pdf(d_in, normalize(w))); }, opt);
    EXPECT_TRUE(r.passed) << "g " << g << ": " << r.message;
    EXPECT_NEAR(r.pdf_integral, 1.0, 1e-3) << "g " << g;
  }
  EXPECT_THROW(PhaseFunction(1.f), Error);
  // Forward scattering for g > 0: cos = dot(d_in, d_out) = 1 is the maximum.
  PhaseFunction fwd(0.5f);
  EXPECT_GT(fwd.p(Vec3(0, 0, 1), Vec3(0, 0, 1)), fwd.p(Vec3(0, 0, 1), Vec3(0, 0, -1)));
  EXPECT_FLOAT_EQ(fwd.max_value(), fwd.p(Vec3(0, 0, 1), Vec3(0, 0, 1)));
}

TEST(Media, TransmittanceEstimatorsUnbiased) {
  // Heterogeneous, with a different extinction per channel (so the hero channel matters).
  GridMedium grid(test_grid(), RGB(1.f, 0.5f, 2.f), RGB(0.6f), PhaseFunction(0.f));
  const Ray ray{Vec3(-1.5f, -0.3f, -0.6f), normalize(Vec3(1.f, 0.25f, 0.4f)), 0.f, kInfinity};
  const float tmax = 2.6f;
  RGB tau = optical_depth(grid, ray, tmax);
  RGB truth(std::exp(-tau.r), std::exp(-tau.g), std::exp(-tau.b));
  ASSERT_GT(tau.b, 1.f);  // a dense enough segment for the estimators to differ from 1
  for (int hero = 0; hero < 3; ++hero) {
    expect_unbiased(
        [&](Sampler& s) {
          ShadowTransmittance t;
          segment_transmittance(grid, ray, tmax, hero, s, t);
          return t.T;
        },
        truth, 100000, "ratio tracking");
    expect_unbiased([&](Sampler& s) { return delta_tracking_transmittance(grid, ray, tmax, hero, s); }, truth, 100000,
                    "delta tracking");
  }
  // Homogeneous: the closed form, exactly.
  HomogeneousMedium h(RGB(0.1f, 0.2f, 0.3f), RGB(0.5f), PhaseFunction(0.3f));
  ShadowTransmittance t;
  Sampler s(1, 1);
  segment_transmittance(h, ray, 2.f, 0, s, t);
  EXPECT_FLOAT_EQ(t.T.g, std::exp(-0.7f * 2.f));
  expect_unbiased([&](Sampler& sm) { return delta_tracking_transmittance(h, ray, 2.f, 1, sm); },
                  exp_neg(RGB(0.6f, 0.7f, 0.8f), 2.f), 100000, "delta tracking, homogeneous");
}

TEST(Media, GridVolumeReadsMitsubaVol) {
  namespace fs = std::filesystem;
  fs::path path = fs::temp_directory_path() / fmt::format("manylight-test-{}.vol", ::getpid());
  auto write = [&](int nx, int ny, int nz, size_t values) {
    std::ofstream out(path, std::ios::binary);
    out.write("VOL\x03", 4);
    int32_t hdr[5] = {1, nx, ny, nz, 1};
    out.write(reinterpret_cast<const char*>(hdr), sizeof hdr);
    float box[6] = {0, 0, 0, 2, 1, 1};
    out.write(reinterpret_cast<const char*>(box), sizeof box);
    for (size_t i = 0; i < values; ++i) {
      float v = float(i);
      out.write(reinterpret_cast<const char*>(&v), 4);
    }
  };
  write(2, 1, 1, 2);
  AABB box;
  GridVolume g = GridVolume::read_vol(path.string(), &box);
  EXPECT_FLOAT_EQ(box.hi.x, 2.f);
  EXPECT_FLOAT_EQ(g.max_value().r, 1.f);
  g.place(Transform::translate(box.lo) * Transform::scale(box.hi - box.lo), false);  // 0.6: corners
  EXPECT_NEAR(g.lookup(Vec3(1.f, 0.5f, 0.5f)).r, 0.5f, 1e-6f);  // halfway between the two samples
  EXPECT_EQ(g.lookup(Vec3(3.f, 0.5f, 0.5f)).r, 0.f);             // outside the box
  write(2, 2, 1, 3);  // 4 values announced, 3 written
  try {
    GridVolume::read_vol(path.string(), nullptr);
    ADD_FAILURE() << "a truncated .vol was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.filename().string()), std::string::npos) << e.what();
  }
  fs::remove(path);
}

namespace {

// A slab z in [0, thickness] (wide in x and y) of `medium`, an index-matched boundary.
Scene slab_scene(MediumRef medium, float thickness) {
  Scene s;
  TriangleMesh box = make_cube_mesh();
  transform_mesh(box, Transform::translate(Vec3(0.f, 0.f, 0.5f * thickness)) *
                          Transform::scale(Vec3(50.f, 50.f, 0.5f * thickness)));
  box.name = "slab";
  box.bsdf = 0;
  box.interior = 0;
  box.medium_transition = box.index_matched = true;
  s.meshes.push_back(box);
  s.bsdfs.push_back(make_diffuse(constant_texture(RGB(0.5f))));
  s.media.push_back(std::move(medium));
  return s;
}

RGB mean_li(const Scene& s, const PathTracer& pt, const Ray& ray, int n) {
  RGB sum(0.f);
  LocalCounts counts;
  for (int i = 0; i < n; ++i) {
    Sampler sampler(3, uint64_t(i));
    sum += pt.li(s, ray, sampler, counts);
  }
  return sum / float(n);
}

}  // namespace

TEST(Media, SlabSingleScatteringClosedForm) {
  // A directional light shining along -z through the slab, the camera looking along +z into it,
  // max_depth 2 (one scattering vertex): every scattering point sends the light on forward
  // (cos 1) toward the camera, and the light and camera paths together cross the slab once:
  //   L = sigma_s p_hg(1) E d exp(-sigma_t d).
  const float d = 1.f, g = 0.3f;
  const RGB sigma_a(0.25f, 0.1f, 0.4f), sigma_s(0.5f, 0.8f, 0.2f), E(2.f, 1.f, 3.f);
  Scene s = slab_scene(std::make_shared<HomogeneousMedium>(sigma_a, sigma_s, PhaseFunction(g)), d);
  s.lights.push_back(make_directional_light(Vec3(0.f, 0.f, -1.f), E));
  s.build();
  ParamSet p;
  p.set("max_depth", "2", "test");
  PathTracer pt(p);
  const Ray ray{Vec3(0.f, 0.f, -1.f), Vec3(0.f, 0.f, 1.f), 0.f, kInfinity};
  RGB L = mean_li(s, pt, ray, 200000);
  PhaseFunction f(g);
  const float p1 = f.p(Vec3(0, 0, 1), Vec3(0, 0, 1));
  for (int c = 0; c < 3; ++c) {
    float truth = sigma_s[c] * p1 * E[c] * d * std::exp(-(sigma_a[c] + sigma_s[c]) * d);
    EXPECT_NEAR(L[c], truth, 0.01f * truth) << "channel " << c;
  }
}

TEST(Media, AreaLightSeenThroughHeterogeneousSlab) {
  // max_depth 1: only the unscattered light, L = Le exp(-optical depth) (delta tracking with
  // null collisions along the camera ray, spectral MIS over the hero channel).
  GridVolume grid = test_grid();
  grid.place(Transform::translate(Vec3(-1.f, -1.f, 0.f)) * Transform::scale(Vec3(2.f, 2.f, 1.f)), true);
  auto medium = std::make_shared<GridMedium>(std::move(grid), RGB(1.f, 0.4f, 2.f), RGB(0.5f), PhaseFunction(0.f));
  Scene s = slab_scene(medium, 1.f);
  TriangleMesh light = make_rectangle_mesh();
  transform_mesh(light, Transform::translate(Vec3(0.f, 0.f, 2.f)) * Transform::scale(Vec3(10.f)));
  for (Vec3& n : light.normals) n = Vec3(0.f, 0.f, -1.f);
  orient_faces_to_normals(light);
  light.name = "light";
  light.bsdf = 0;
  const RGB Le(1.f, 2.f, 0.5f);
  s.lights.push_back(make_area_light(light, Le));
  light.light = 0;
  s.meshes.push_back(light);
  s.build();
  ParamSet p;
  p.set("max_depth", "1", "test");
  PathTracer pt(p);
  const Ray ray{Vec3(0.1f, -0.2f, -1.f), normalize(Vec3(0.05f, 0.1f, 1.f)), 0.f, kInfinity};
  RGB L = mean_li(s, pt, ray, 100000);
  RGB tau = optical_depth(*medium, ray, 4.f);
  for (int c = 0; c < 3; ++c) {
    float truth = Le[c] * std::exp(-tau[c]);
    EXPECT_NEAR(L[c], truth, 0.015f * truth) << "channel " << c;
  }
}

TEST(Media, HeterogeneousSlabSingleScatteringClosedForm) {
  // As SlabSingleScatteringClosedForm with a grid medium of constant albedo a: along the z axis
  // the camera and light paths together still cross the slab once, so
  //   L = p_hg(1) E exp(-tau) a tau,  tau = the optical depth across the slab
  // (ratio tracking toward the light, delta tracking with null collisions from the camera).
  GridVolume grid = test_grid();
  grid.place(Transform::translate(Vec3(-1.f, -1.f, 0.f)) * Transform::scale(Vec3(2.f, 2.f, 1.f)), true);
  const RGB scale(1.f, 0.4f, 2.f), albedo(0.6f, 0.9f, 0.3f), E(1.f, 2.f, 1.f);
  const float g = -0.2f;
  auto medium = std::make_shared<GridMedium>(std::move(grid), scale, albedo, PhaseFunction(g));
  Scene s = slab_scene(medium, 1.f);
  s.lights.push_back(make_directional_light(Vec3(0.f, 0.f, -1.f), E));
  s.build();
  ParamSet p;
  p.set("max_depth", "2", "test");
  PathTracer pt(p);
  const Ray ray{Vec3(0.3f, -0.1f, -1.f), Vec3(0.f, 0.f, 1.f), 0.f, kInfinity};
  RGB L = mean_li(s, pt, ray, 200000);
  RGB tau = optical_depth(*medium, Ray{Vec3(0.3f, -0.1f, 0.f), Vec3(0.f, 0.f, 1.f)}, 1.f);
  const float p1 = PhaseFunction(g).p(Vec3(0, 0, 1), Vec3(0, 0, 1));
  for (int c = 0; c < 3; ++c) {
    float truth = p1 * E[c] * std::exp(-tau[c]) * albedo[c] * tau[c];
    EXPECT_NEAR(L[c], truth, 0.015f * truth) << "channel " << c;
  }
}

TEST(Media, PointLightSingleScatteringEquiangularAndDistanceSampling) {
  // A point light inside a slab z in [0, 2], the camera ray along the z axis past it at distance
  // 0.3, max_depth 2 (single scattering):
  //   L = integral over the ray of exp(-sigma_t t) sigma_s p(d, wi) I / r^2 exp(-sigma_t r) dt,
  // by quadrature. Equiangular sampling (MIS with distance sampling) and distance sampling
  // alone must both converge to it; equiangular with far less noise.
  const RGB sigma_a(0.1f, 0.3f, 0.05f), sigma_s(0.6f, 0.4f, 0.9f), I(1.f, 2.f, 0.5f);
  const float g = 0.4f;
  const Vec3 light_pos(0.f, 0.3f, 1.f);
  Scene s = slab_scene(std::make_shared<HomogeneousMedium>(sigma_a, sigma_s, PhaseFunction(g)), 2.f);
  s.lights.push_back(make_point_light(light_pos, I));
  s.build();
  const Ray ray{Vec3(0.f, 0.f, -1.f), Vec3(0.f, 0.f, 1.f), 0.f, kInfinity};
  PhaseFunction f(g);
  RGB truth(0.f);
  const int steps = 200000;
  for (int i = 0; i < steps; ++i) {
    float t = 2.f * (float(i) + 0.5f) / float(steps);
    Vec3 x(0.f, 0.f, t), to = light_pos - x;
    float r = length(to);
    RGB sigma_t = sigma_a + sigma_s;
    truth += exp_neg(sigma_t, t + r) * sigma_s * I * (f.p(ray.d, to / r) / (r * r) * 2.f / float(steps));
  }
  double variance[2] = {0, 0};
  for (bool equiangular : {true, false}) {
    ParamSet p;
    p.set("max_depth", "2", "test");
    p.set("equiangular", equiangular ? "true" : "false", "test");
    PathTracer pt(p);
    pt.prepare(s);
    const int n = equiangular ? 20000 : 400000;
    double sq = 0;
    RGB sum(0.f);
    LocalCounts counts;
    for (int i = 0; i < n; ++i) {
      Sampler sampler(5, uint64_t(i));
      RGB L = pt.li(s, ray, sampler, counts);
      sum += L;
      sq += double(L.g) * L.g;
    }
    RGB mean = sum / float(n);
    double var = sq / n - double(mean.g) * mean.g;
    std::printf("[point light in a slab] %s: mean %.5f %.5f %.5f (truth %.5f %.5f %.5f), per-sample variance %.4g\n",
                equiangular ? "equiangular + distance sampling" : "distance sampling", mean.r, mean.g, mean.b,
                truth.r, truth.g, truth.b, var);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean[c], truth[c], 0.015f * truth[c]) << "channel " << c;
    variance[equiangular ? 0 : 1] = var;
  }
  // Measured: 0.0216 against 0.084 per sample (3.9x).
  EXPECT_LT(variance[0], 0.5 * variance[1]);
}
