// Core math: transforms, warps, discrete distributions, parameters, RNG determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

#include "core/error.h"
#include "core/params.h"
#include "core/sampler.h"
#include "core/sampling.h"
#include "core/transform.h"

using namespace ml;

static void expect_near(const Vec3& a, const Vec3& b, float tol = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(CoreTransform, ComposeAndInvert) {
  Transform t = Transform::translate(Vec3(1, 2, 3)) * Transform::rotate(90, Vec3(0, 0, 1)) * Transform::scale(Vec3(2, 2, 2));
  expect_near(t.point(Vec3(1, 0, 0)), Vec3(1, 4, 3));
  expect_near(t.inverse().point(t.point(Vec3(0.3f, -0.7f, 2.f))), Vec3(0.3f, -0.7f, 2.f));
  expect_near(t.vector(Vec3(1, 0, 0)), Vec3(0, 2, 0));
  // Normals stay perpendicular to transformed tangents under non-uniform scale.
  Transform s = Transform::scale(Vec3(1, 4, 1));
  Vec3 n = s.normal(Vec3(1, 1, 0));
  Vec3 tangent = s.vector(Vec3(1, -1, 0));
  EXPECT_NEAR(dot(n, tangent), 0.f, 1e-5f);
  EXPECT_TRUE(Transform::scale(Vec3(-1, 1, 1)).flips_handedness());
}

TEST(CoreTransform, LookatIsMitsubaConvention) {
  Transform t = Transform::lookat(Vec3(0, 1, 6.8f), Vec3(0, 1, 0), Vec3(0, 1, 0));
  expect_near(t.point(Vec3(0, 0, 0)), Vec3(0, 1, 6.8f));
  expect_near(t.vector(Vec3(0, 0, 1)), Vec3(0, 0, -1));  // looks at the target
  expect_near(t.vector(Vec3(0, 1, 0)), Vec3(0, 1, 0));
  // Local +x is image-left: looking down -z with y up, left is -x.
  expect_near(t.vector(Vec3(1, 0, 0)), Vec3(-1, 0, 0));
}

TEST(CoreTransform, SingularMatrixIsAnError) {
  Mat4 m;
  m(1, 1) = 0;
  EXPECT_THROW(Transform{m}, Error);
  EXPECT_THROW(Transform::lookat(Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 1, 0)), Error);
  EXPECT_THROW(Transform::lookat(Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0, 1, 0)), Error);
}

TEST(CoreSampling, WarpsStayInTheirDomains) {
  PCG32 rng;
  for (int i = 0; i < 10000; ++i) {
    Vec2 u(rng.next_float(), rng.next_float());
    Vec3 c = square_to_cosine_hemisphere(u);
    EXPECT_GT(c.z, 0.f);
    EXPECT_NEAR(length(c), 1.f, 1e-4f);
    EXPECT_NEAR(length(square_to_uniform_sphere(u)), 1.f, 1e-4f);
    Vec3 cone = square_to_uniform_cone(u, 0.8f);
    EXPECT_GE(cone.z, 0.8f - 1e-5f);
    Vec2 b = square_to_uniform_triangle(u);
    EXPECT_GE(b.x, 0.f);
    EXPECT_GE(b.y, 0.f);
    EXPECT_LE(b.x + b.y, 1.f + 1e-6f);
    Vec2 d = square_to_concentric_disk(u);
    EXPECT_LE(d.x * d.x + d.y * d.y, 1.f + 1e-5f);
  }
}

// The probability a distribution returns equals its pmf (pbrt's lightsamplers_test idea).
TEST(CoreSampling, Distribution1DFrequenciesMatchPmf) {
  std::vector<float> w = {1.f, 0.f, 3.f, 6.f, 0.5f};
  Distribution1D d(w);
  PCG32 rng(7, 11);
  std::vector<int> count(w.size(), 0);
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    float pmf;
    size_t k = d.sample_discrete(rng.next_float(), &pmf);
    EXPECT_FLOAT_EQ(pmf, d.pmf(k));
    ++count[k];
  }
  EXPECT_EQ(count[1], 0);  // a zero-weight bin is never chosen
  for (size_t k = 0; k < w.size(); ++k) {
    double p = d.pmf(k), sigma = std::sqrt(n * p * (1 - p)) + 1;
    EXPECT_NEAR(count[k], n * p, 5 * sigma) << "bin " << k;
  }
  float pdf;
  float x = d.sample_continuous(0.5f, &pdf);
  EXPECT_NEAR(pdf, d.pdf_continuous(x), 1e-6f);
}

TEST(CoreSampling, Distribution2DPdfIntegratesToOne) {
  const int nx = 8, ny = 4;
  std::vector<float> w(nx * ny);
  for (int i = 0; i < nx * ny; ++i) w[i] = float((i * 7) % 5);
  Distribution2D d(w, nx, ny);
  double integral = 0;
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) integral += d.pdf(Vec2((x + 0.5f) / nx, (y + 0.5f) / ny)) / (nx * ny);
  EXPECT_NEAR(integral, 1.0, 1e-5);
  PCG32 rng;
  for (int i = 0; i < 1000; ++i) {
    float pdf;
    Vec2 p = d.sample(Vec2(rng.next_float(), rng.next_float()), &pdf);
    EXPECT_NEAR(pdf, d.pdf(p), 1e-4f * pdf);
    EXPECT_GT(pdf, 0.f);
  }
}

TEST(CoreRng, SamplerDependsOnlyOnSeedAndStream) {
  Sampler a(42, 7), b(42, 7), c(42, 8);
  for (int i = 0; i < 10; ++i) {
    float va = a.next_1d();
    EXPECT_EQ(va, b.next_1d());
    EXPECT_GE(va, 0.f);
    EXPECT_LT(va, 1.f);
  }
  EXPECT_NE(Sampler(42, 7).next_1d(), c.next_1d());
  PCG32 r1, r2;
  for (int i = 0; i < 37; ++i) r1.next_u32();
  r2.advance(37);
  EXPECT_EQ(r1.next_u32(), r2.next_u32());
}

TEST(CoreParams, ReadsMarkUsedAndBadValuesAreErrors) {
  ParamSet p;
  p.set("max_depth", "5", "cli");
  p.set("typo", "1", "cli");
  p.set("ratio", "abc", "cli");
  EXPECT_EQ(p.get_int("max_depth", -1), 5);
  EXPECT_EQ(p.get_int("absent", 3), 3);
  EXPECT_THROW(p.get_float("ratio", 0.f), Error);
  auto unused = p.unused();
  ASSERT_EQ(unused.size(), 1u);
  EXPECT_EQ(unused[0], "typo");
}
