// BSDF tests (suites Bsdf*): the chi-square helper itself; chi-square of sample() against pdf()
// for every non-delta BSDF at several wo and roughnesses (GGX and Beckmann, anisotropic too) and
// of the microfacet visible-normal sampler; consistency of sample()'s pdf and weight with pdf()
// and f(); reciprocity, one-sidedness and twosided; Snell's law and thin panes; Fresnel closed
// forms; texture lookup at ctx.uv; to_string(); the errors bad parameters raise. Energy (white
// furnace) and max_f_cos tests are in test_bsdfs_energy.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "bsdf_test_util.h"
#include "manylight/evaluate/material_bounds.h"
#include "chi2.h"
#include "core/error.h"
#include "core/sampling.h"
#include "scene/bsdfs.h"
#include "scene/bsdfs/fresnel.h"
#include "scene/bsdfs/microfacet.h"

namespace ml {
namespace {

using namespace bsdf_test;

// ---------------------------------------------------------------------------------------------
// The chi-square helper itself.

TEST(BsdfChi2Helper, AcceptsCosineHemisphere) {
  chi2::Options opt;
  opt.num_tests = 2;
  auto r = chi2::run([](PCG32& rng) -> std::optional<Vec3> { return square_to_cosine_hemisphere({rng.next_float(), rng.next_float()}); },
                     [](const Vec3& w) { return double(cosine_hemisphere_pdf(w)); }, opt);
  EXPECT_TRUE(r.passed) << r.message;
  EXPECT_NEAR(r.pdf_integral, 1.0, 1e-4);
}

TEST(BsdfChi2Helper, RejectsWrongPdf) {
  chi2::Options opt;
  opt.num_tests = 2;
  // Uniform pdf claimed for a cosine-weighted sampler.
  auto r = chi2::run([](PCG32& rng) -> std::optional<Vec3> { return square_to_cosine_hemisphere({rng.next_float(), rng.next_float()}); },
                     [](const Vec3& w) { return w.z > 0 ? double(kInv2Pi) : 0.0; }, opt);
  EXPECT_FALSE(r.passed) << r.message;
  // A 2% lobe error: a cosine lobe sampled, a slightly sharper one claimed.
  opt.sample_count = 1000000;
  auto r2 = chi2::run(
      [](PCG32& rng) -> std::optional<Vec3> { return square_to_cosine_hemisphere({rng.next_float(), rng.next_float()}); },
      [](const Vec3& w) { return w.z > 0 ? std::pow(double(w.z), 1.04) * 2.04 * kInv2Pi : 0.0; }, opt);
  EXPECT_FALSE(r2.passed) << r2.message;
}

TEST(BsdfChi2Helper, IncompleteGamma) {
  // P(1, x) = 1 - exp(-x); chi2 with 2 dof has survival exp(-x/2).
  EXPECT_NEAR(chi2::regularized_gamma_p(1.0, 0.7), 1 - std::exp(-0.7), 1e-12);
  EXPECT_NEAR(chi2::regularized_gamma_p(1.0, 5.0), 1 - std::exp(-5.0), 1e-12);
  EXPECT_NEAR(chi2::chi2_survival(3.0, 2), std::exp(-1.5), 1e-12);
  // Tabulated upper critical values: chi2(10 dof) 0.05 at 18.307, chi2(1 dof) 0.01 at 6.635.
  EXPECT_NEAR(chi2::chi2_survival(18.307, 10), 0.05, 1e-4);
  EXPECT_NEAR(chi2::chi2_survival(6.635, 1), 0.01, 1e-4);
  // Large dof: the median of chi2(k) is about k (1 - 2 / (9k))^3.
  double k = 1000, med = k * std::pow(1 - 2 / (9 * k), 3);
  EXPECT_NEAR(chi2::chi2_survival(med, 1000), 0.5, 2e-3);
}

TEST(BsdfChi2Helper, IntegratesNarrowPeak) {
  // A normalised cos^500 lobe tilted off a cell centre integrates to 1 over the sphere.
  Vec3 axis = dir(33, 71);
  chi2::PdfFn pdf = [&](const Vec3& w) {
    double c = dot(w, axis);
    return c > 0 ? 501 * kInv2Pi * std::pow(c, 500.0) : 0.0;
  };
  double total = 0;
  for (int it = 0; it < 20; ++it)
    for (int ip = 0; ip < 40; ++ip)
      total += chi2::integrate_cell(pdf, it * kPi / 20, (it + 1) * kPi / 20, ip * kPi / 20, (ip + 1) * kPi / 20, 1e-7, 6);
  EXPECT_NEAR(total, 1.0, 2e-3);
}

// ---------------------------------------------------------------------------------------------
// Chi-square of sample() against pdf() and sample() consistency, for every non-delta BSDF.

struct Chi2Case {
  std::string name;
  std::function<BSDFRef()> make;
  std::vector<Vec3> wos;
};
// Test names come from `name`; print only that too (not the bytes of the struct).
void PrintTo(const Chi2Case& c, std::ostream* os) { *os << c.name; }

std::vector<Vec3> standard_wos() { return {dir(0, 0), dir(42, 30), dir(78, 200)}; }
std::vector<Vec3> below_wos() { return {dir(170, 10), dir(120, 250)}; }

std::vector<Chi2Case> chi2_cases() {
  using MT = MicrofacetType;
  return {
      {"diffuse", [] { return make_diffuse(C(0.7f)); }, standard_wos()},
      {"phong_n20", [] { return make_phong(C(0.3f), C(0.6f), 20.f); }, standard_wos()},
      {"phong_n300", [] { return make_phong(C(0.1f), C(0.8f), 300.f); }, standard_wos()},
      {"phong_ks_only", [] { return make_phong(C(0.f), C(1.f), 8.f); }, standard_wos()},
      {"roughconductor_ggx_0.05", [] { return make_rough_conductor(MT::GGX, 0.05f, 0.05f, kGoldEta, kGoldK, C(1.f)); }, standard_wos()},
      {"roughconductor_ggx_0.5", [] { return make_rough_conductor(MT::GGX, 0.5f, 0.5f, kGoldEta, kGoldK, C(1.f)); }, standard_wos()},
      {"roughconductor_ggx_1.2", [] { return make_rough_conductor(MT::GGX, 1.2f, 1.2f, RGB(0.f), RGB(1.f), C(1.f)); }, standard_wos()},
      {"roughconductor_ggx_aniso", [] { return make_rough_conductor(MT::GGX, 0.08f, 0.45f, kGoldEta, kGoldK, C(1.f)); }, standard_wos()},
      {"roughconductor_beckmann_0.05", [] { return make_rough_conductor(MT::Beckmann, 0.05f, 0.05f, kGoldEta, kGoldK, C(1.f)); }, standard_wos()},
      {"roughconductor_beckmann_0.4", [] { return make_rough_conductor(MT::Beckmann, 0.4f, 0.4f, kGoldEta, kGoldK, C(1.f)); }, standard_wos()},
      {"roughconductor_beckmann_1.0", [] { return make_rough_conductor(MT::Beckmann, 1.0f, 1.0f, RGB(0.f), RGB(1.f), C(1.f)); }, standard_wos()},
      {"roughconductor_beckmann_aniso", [] { return make_rough_conductor(MT::Beckmann, 0.5f, 0.1f, kGoldEta, kGoldK, C(1.f)); }, standard_wos()},
      {"plastic_diffuse_part", [] { return make_plastic(1.49f, 1.000277f, C(0.5f), C(1.f), false); }, standard_wos()},
      {"roughplastic_ggx_0.1", [] { return make_rough_plastic(MT::GGX, 0.1f, 1.49f, 1.f, C(0.5f), C(1.f), false); }, standard_wos()},
      {"roughplastic_beckmann_0.3", [] { return make_rough_plastic(MT::Beckmann, 0.3f, 1.5f, 1.f, C(0.8f, 0.4f, 0.2f), C(1.f), true); }, standard_wos()},
      {"roughplastic_ggx_0.8", [] { return make_rough_plastic(MT::GGX, 0.8f, 1.9f, 1.f, C(0.2f), C(0.7f), false); }, standard_wos()},
      {"principled_dielectric", [] { return make_principled(C(0.8f, 0.5f, 0.3f), 0.f, 0.5f, 0.5f); }, standard_wos()},
      {"principled_metal", [] { return make_principled(C(0.9f, 0.6f, 0.2f), 1.f, 0.2f, 0.5f); }, standard_wos()},
      {"principled_mixed_smooth", [] { return make_principled(C(0.5f), 0.4f, 0.1f, 1.f); }, standard_wos()},
      {"twosided_roughconductor", [] { return make_twosided(make_rough_conductor(MT::GGX, 0.3f, 0.3f, kGoldEta, kGoldK, C(1.f))); }, below_wos()},
      {"twosided_diffuse", [] { return make_twosided(make_diffuse(C(0.5f))); }, below_wos()},
  };
}

int num_chi2_tests() {
  int n = 2 /* microfacet VNDF tests */ * 6;
  for (const auto& c : chi2_cases()) n += int(c.wos.size());
  return n;
}

class BsdfChi2 : public ::testing::TestWithParam<Chi2Case> {};

TEST_P(BsdfChi2, SampleMatchesPdf) {
  const Chi2Case& c = GetParam();
  BSDFRef bsdf = c.make();
  BSDFContext ctx;
  ctx.uv = Vec2(0.3f, 0.6f);
  for (const Vec3& wo : c.wos) {
    SCOPED_TRACE(c.name + " wo=" + to_string(wo));
    // Consistency: the returned pdf is pdf(wi), the weight f |cos| / pdf, all finite.
    PCG32 rng(7, 11);
    int valid = 0;
    for (int i = 0; i < 4000; ++i) {
      BSDFSample s = draw(*bsdf, ctx, wo, rng);
      if (!s.valid()) continue;
      ++valid;
      ASSERT_TRUE(is_finite(s.wi) && s.weight.is_finite() && std::isfinite(s.pdf));
      ASSERT_NEAR(length(s.wi), 1.f, 1e-4f);
      ASSERT_FALSE(s.weight.has_negative());
      if (s.lobe & kLobeSpecular) continue;
      float p = bsdf->pdf(ctx, wo, s.wi);
      ASSERT_NEAR(s.pdf, p, 1e-3f * p + 1e-6f) << "sampled pdf differs from pdf(wi)";
      RGB expect = bsdf->f(ctx, wo, s.wi) * (std::abs(s.wi.z) / p);
      for (int ch = 0; ch < 3; ++ch)
        ASSERT_NEAR(s.weight[ch], expect[ch], 2e-3f * expect[ch] + 1e-6f) << "weight differs from f |cos| / pdf";
    }
    EXPECT_GT(valid, 1000);
    chi2::Options opt;
    opt.num_tests = num_chi2_tests();
    opt.sample_count = 200000;
    opt.seed = 1234;
    auto r = chi2::run(
        [&](PCG32& rng2) -> std::optional<Vec3> {
          BSDFSample s = draw(*bsdf, ctx, wo, rng2);
          if (!s.valid() || (s.lobe & kLobeSpecular)) return std::nullopt;
          return s.wi;
        },
        [&](const Vec3& wi) { return double(bsdf->pdf(ctx, wo, wi)); }, opt);
    EXPECT_TRUE(r.passed) << r.message;
    // Without a delta lobe the pdf integrates to the fraction of valid samples.
    double frac = double(r.valid_samples) / double(opt.sample_count);
    if (!bsdf->has_delta()) {
      EXPECT_NEAR(r.pdf_integral, frac, 0.01) << r.message;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(BsdfSampling, BsdfChi2, ::testing::ValuesIn(chi2_cases()),
                         [](const ::testing::TestParamInfo<Chi2Case>& info) {
                           std::string n = info.param.name;
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

// The microfacet distributions directly: visible-normal sampling against pdf_visible, which must
// integrate to 1 (it does only if D, Lambda and the sampler agree).
TEST(BsdfMicrofacet, VisibleNormalSampling) {
  struct Dist { MicrofacetType type; float ax, ay; };
  const Dist dists[] = {{MicrofacetType::GGX, 0.3f, 0.3f}, {MicrofacetType::GGX, 0.1f, 0.6f},
                        {MicrofacetType::Beckmann, 0.3f, 0.3f}, {MicrofacetType::Beckmann, 0.7f, 0.15f}};
  const Vec3 wos[] = {dir(0, 0), dir(60, 40), dir(85, 130)};
  int runs = 0;
  for (const Dist& d : dists)
    for (const Vec3& wo : wos) {
      if (runs++ >= 12) break;
      Microfacet m(d.type, d.ax, d.ay);
      SCOPED_TRACE(m.to_string() + " wo=" + to_string(wo));
      chi2::Options opt;
      opt.num_tests = num_chi2_tests();
      opt.sample_count = 150000;
      auto r = chi2::run([&](PCG32& rng) -> std::optional<Vec3> { return m.sample_visible(wo, {rng.next_float(), rng.next_float()}); },
                         [&](const Vec3& n) { return double(m.pdf_visible(wo, n)); }, opt);
      EXPECT_TRUE(r.passed) << r.message;
      EXPECT_NEAR(r.pdf_integral, 1.0, 3e-3) << r.message;
    }
}

TEST(BsdfMicrofacet, ProjectedAreaIsOne) {
  // integral D(m) cos(m) dm = 1 (the defining normalisation), and D <= max_D.
  for (MicrofacetType t : {MicrofacetType::GGX, MicrofacetType::Beckmann})
    for (auto [ax, ay] : {std::pair{0.2f, 0.2f}, std::pair{0.9f, 0.3f}, std::pair{1.5f, 1.5f}}) {
      Microfacet m(t, ax, ay);
      chi2::PdfFn f = [&](const Vec3& n) { return double(m.D(n)) * std::max(0.f, n.z); };
      double total = 0;
      for (int it = 0; it < 10; ++it)
        for (int ip = 0; ip < 8; ++ip)
          total += chi2::integrate_cell(f, it * kPi / 20, (it + 1) * kPi / 20, ip * kPi / 4, (ip + 1) * kPi / 4, 1e-8, 7);
      EXPECT_NEAR(total, 1.0, 2e-3) << m.to_string();
      PCG32 rng(3, 4);
      for (int i = 0; i < 20000; ++i) {
        Vec3 n = square_to_uniform_hemisphere({rng.next_float(), rng.next_float()});
        ASSERT_LE(m.D(n), m.max_D() * 1.0001f) << m.to_string() << " n=" << to_string(n);
      }
    }
}

TEST(BsdfMicrofacet, ErfInverse) {
  for (double x : {-3.5, -2.0, -0.7, -1e-3, 0.0, 0.2, 1.1, 2.9})
    EXPECT_NEAR(erfinv(std::erf(x)), x, 1e-9 * std::max(1.0, std::abs(x)));
}

// ---------------------------------------------------------------------------------------------
// Reciprocity, one-sidedness, twosided.


TEST(BsdfReciprocity, ReflectionIsSymmetric) {
  BSDFContext ctx;
  PCG32 rng(1, 2);
  for (auto& [name, b] : reflection_bsdfs()) {
    BSDFRef two = make_twosided(b);
    for (int i = 0; i < 2000; ++i) {
      Vec3 a = square_to_uniform_hemisphere({rng.next_float(), rng.next_float()});
      Vec3 c = square_to_uniform_hemisphere({rng.next_float(), rng.next_float()});
      RGB f1 = b->f(ctx, a, c), f2 = b->f(ctx, c, a);
      for (int ch = 0; ch < 3; ++ch) ASSERT_NEAR(f1[ch], f2[ch], 1e-4f * std::max(f1[ch], 1.f)) << name;
      RGB g1 = two->f(ctx, Vec3(a.x, a.y, -a.z), Vec3(c.x, c.y, -c.z)), g2 = two->f(ctx, Vec3(c.x, c.y, -c.z), Vec3(a.x, a.y, -a.z));
      for (int ch = 0; ch < 3; ++ch) ASSERT_NEAR(g1[ch], g2[ch], 1e-4f * std::max(g1[ch], 1.f)) << "twosided " << name;
    }
  }
}

TEST(BsdfOneSided, BlackBelowAndAcross) {
  BSDFContext ctx;
  PCG32 rng(5, 6);
  for (auto& [name, b] : reflection_bsdfs()) {
    BSDFRef two = make_twosided(b);
    for (int i = 0; i < 500; ++i) {
      Vec3 up = square_to_uniform_hemisphere({rng.next_float(), rng.next_float()});
      Vec3 up2 = square_to_uniform_hemisphere({rng.next_float(), rng.next_float()});
      Vec3 down(up.x, up.y, -up.z), down2(up2.x, up2.y, -up2.z);
      // wo below: nothing, and sample() fails.
      ASSERT_TRUE(b->f(ctx, down, down2).is_black()) << name;
      ASSERT_TRUE(b->f(ctx, down, up2).is_black()) << name;
      ASSERT_EQ(b->pdf(ctx, down, down2), 0.f) << name;
      ASSERT_FALSE(draw(*b, ctx, down, rng).valid()) << name;
      ASSERT_EQ(max_f_cos(*b, ctx, down), 0.f) << name;
      // wi below a front-side wo: nothing (reflection only).
      ASSERT_TRUE(b->f(ctx, up, down2).is_black()) << name;
      ASSERT_EQ(b->pdf(ctx, up, down2), 0.f) << name;
      // twosided: the back face mirrors the front, and opposite sides stay black.
      RGB front = b->f(ctx, up, up2), back = two->f(ctx, down, down2);
      for (int ch = 0; ch < 3; ++ch) ASSERT_FLOAT_EQ(front[ch], back[ch]) << name;
      ASSERT_FLOAT_EQ(b->pdf(ctx, up, up2), two->pdf(ctx, down, down2)) << name;
      ASSERT_TRUE(two->f(ctx, down, up2).is_black()) << name;
      ASSERT_TRUE(two->f(ctx, up, down2).is_black()) << name;
      ASSERT_EQ(two->pdf(ctx, down, up2), 0.f) << name;
      BSDFSample s = draw(*two, ctx, down, rng);
      if (s.valid()) {
        ASSERT_LT(s.wi.z, 0.f) << name;
      }
    }
  }
  // Smooth conductors reflect only from the front too.
  BSDFRef mirror = make_conductor(RGB(0.f), RGB(1.f), C(1.f));
  EXPECT_FALSE(mirror->sample(ctx, dir(120, 0), 0.5f, {0.5f, 0.5f}).valid());
  BSDFSample s = make_twosided(mirror)->sample(ctx, dir(120, 0), 0.5f, {0.5f, 0.5f});
  ASSERT_TRUE(s.valid());
  EXPECT_NEAR(s.wi.z, dir(120, 0).z, 1e-6f);
  EXPECT_THROW(make_twosided(make_dielectric(1.5f, 1.f, C(1.f), C(1.f))), Error);
}

// ---------------------------------------------------------------------------------------------
// Smooth dielectrics: Snell's law, total internal reflection, thin panes.

TEST(BsdfDielectric, RefractionObeysSnell) {
  const float eta = 1.5f;
  BSDFRef glass = make_dielectric(eta, 1.f, C(1.f), C(1.f));
  BSDFContext ctx;
  for (float th : {1.f, 20.f, 45.f, 70.f, 89.f})
    for (bool inside : {false, true}) {
      Vec3 wo = dir(inside ? 180.f - th : th, 37.f);
      const float n_o = inside ? eta : 1.f, n_i = inside ? 1.f : eta;
      float sin_o = std::sqrt(std::max(0.f, 1 - wo.z * wo.z));
      BSDFSample s = glass->sample(ctx, wo, 0.99999f, {0.3f, 0.3f});
      if (n_o * sin_o > n_i) {
        // Beyond the critical angle: total internal reflection, always.
        EXPECT_TRUE(s.lobe & kLobeReflection) << th;
        EXPECT_NEAR(s.pdf, 1.f, 1e-6f);
        continue;
      }
      ASSERT_TRUE(s.lobe & kLobeTransmission) << "theta=" << th << " inside=" << inside;
      float sin_i = std::sqrt(std::max(0.f, 1 - s.wi.z * s.wi.z));
      EXPECT_NEAR(n_o * sin_o, n_i * sin_i, 1e-5f) << "Snell, theta=" << th << " inside=" << inside;
      EXPECT_LT(s.wi.z * wo.z, 0.f);  // crosses the surface
      EXPECT_NEAR(length(s.wi), 1.f, 1e-5f);
      // The refracted direction lies in the plane of incidence, on the opposite azimuth.
      EXPECT_NEAR(s.wi.x * wo.y - s.wi.y * wo.x, 0.f, 1e-5f);
      EXPECT_LE(s.wi.x * wo.x + s.wi.y * wo.y, 0.f);
      EXPECT_NEAR(s.eta, n_i / n_o, 1e-6f);
      // Reflection: the mirror direction, with probability F.
      BSDFSample r = glass->sample(ctx, wo, 0.f, {0.3f, 0.3f});
      ASSERT_TRUE(r.lobe & kLobeReflection);
      EXPECT_NEAR(r.wi.x, -wo.x, 1e-6f);
      EXPECT_NEAR(r.wi.z, wo.z, 1e-6f);
      EXPECT_NEAR(r.pdf, fresnel_dielectric(wo.z, eta), 1e-6f);
      EXPECT_EQ(r.eta, 1.f);
      EXPECT_TRUE(glass->f(ctx, wo, s.wi).is_black());
      EXPECT_EQ(glass->pdf(ctx, wo, s.wi), 0.f);
    }
  EXPECT_TRUE(glass->is_delta());
}

TEST(BsdfDielectric, ThinPaneGoesStraightThrough) {
  BSDFRef pane = make_thin_dielectric(1.5f, 1.f, C(1.f), C(0.8f));
  BSDFContext ctx;
  for (float th : {0.f, 40.f, 140.f}) {
    Vec3 wo = dir(th, 60.f);
    BSDFSample t = pane->sample(ctx, wo, 0.9999f, {});
    ASSERT_TRUE(t.lobe & kLobeTransmission);
    EXPECT_NEAR(t.wi.x, -wo.x, 1e-6f);
    EXPECT_NEAR(t.wi.z, -wo.z, 1e-6f);
    EXPECT_NEAR(t.weight.r, 0.8f, 1e-6f);
    EXPECT_EQ(t.eta, 1.f);
    // The reflection probability sums the inter-reflections: 2R / (1 + R).
    float r1 = fresnel_dielectric(std::abs(wo.z), 1.5f);
    BSDFSample r = pane->sample(ctx, wo, 0.f, {});
    EXPECT_NEAR(r.pdf, 2 * r1 / (1 + r1), 1e-6f);
    EXPECT_NEAR(r.wi.z, wo.z, 1e-6f);
  }
}

// ---------------------------------------------------------------------------------------------
// Fresnel closed forms.

TEST(BsdfFresnel, NormalIncidenceClosedForms) {
  for (float eta : {1.33f, 1.5f, 2.4f, 0.7f}) {
    float r0 = (eta - 1) / (eta + 1);
    EXPECT_NEAR(fresnel_dielectric(1.f, eta), r0 * r0, 1e-6f) << eta;
    // From inside, the same at normal incidence.
    EXPECT_NEAR(fresnel_dielectric(-1.f, eta), r0 * r0, 1e-6f) << eta;
  }
  EXPECT_EQ(fresnel_dielectric(0.7f, 1.f), 0.f);
  for (auto [eta, k] : {std::pair{0.2f, 3.9f}, std::pair{1.3f, 7.0f}, std::pair{2.5f, 0.f}, std::pair{0.f, 1.f}}) {
    float expect = ((eta - 1) * (eta - 1) + k * k) / ((eta + 1) * (eta + 1) + k * k);
    EXPECT_NEAR(fresnel_conductor(1.f, eta, k), expect, 1e-5f) << eta << " " << k;
    // A conductor with k = 0 is a dielectric.
    if (k == 0.f) {
      for (float c : {0.2f, 0.5f, 0.9f}) EXPECT_NEAR(fresnel_conductor(c, eta, 0.f), fresnel_dielectric(c, eta), 1e-5f);
    }
    EXPECT_NEAR(fresnel_conductor(0.f, eta, k), 1.f, 1e-5f);  // grazing
  }
  // eta = 0, k = 1 is a perfect mirror at every angle (Mitsuba's conductor default).
  for (float c : {0.05f, 0.3f, 0.8f}) EXPECT_NEAR(fresnel_conductor(c, 0.f, 1.f), 1.f, 1e-6f);
}

TEST(BsdfFresnel, SnellSymmetryAndTotalInternalReflection) {
  const float eta = 1.5f;
  for (float c : {0.1f, 0.4f, 0.8f, 1.f}) {
    float ct;
    float r = fresnel_dielectric(c, eta, &ct);
    EXPECT_LT(ct, 0.f);
    // The same interface crossed the other way along the refracted ray reflects the same.
    float ct2;
    EXPECT_NEAR(fresnel_dielectric(ct, eta, &ct2), r, 1e-5f);
    EXPECT_NEAR(ct2, c, 1e-5f);
  }
  // Inside, beyond the critical angle asin(1 / 1.5) = 41.8 deg: everything reflects.
  float ct;
  EXPECT_EQ(fresnel_dielectric(-std::cos(50.f * kPi / 180.f), eta, &ct), 1.f);
  EXPECT_EQ(ct, 0.f);
  // Diffuse reflectance: 1 - Fdr(1/eta) = (1 - Fdr(eta)) / eta^2 (Stokes / reciprocity), and
  // Fdr(1.5) ~ 0.092 from outside, ~0.596 from inside (d'Eon & Irving 2011, Fig. 3).
  for (double e : {1.2, 1.5, 2.0}) {
    EXPECT_NEAR(1 - fresnel_diffuse_reflectance(1 / e), (1 - fresnel_diffuse_reflectance(e)) / (e * e), 2e-6) << e;
  }
  EXPECT_NEAR(fresnel_diffuse_reflectance(1.5), 0.0918, 1e-3);
  EXPECT_NEAR(fresnel_diffuse_reflectance(1 / 1.5), 0.5963, 1e-3);
}

// ---------------------------------------------------------------------------------------------
// Textures, parameter errors, to_string().

// A texture that reports where it was looked up.
class UvTexture final : public Texture {
 public:
  RGB eval(Vec2 uv) const override { return RGB(uv.x, uv.y, 0.25f); }
  RGB mean() const override { return RGB(0.5f, 0.5f, 0.25f); }
  RGB max_value() const override { return RGB(1.f, 1.f, 0.25f); }
  std::string to_string() const override { return "uv"; }
};

TEST(BsdfTextures, EvaluatedAtContextUv) {
  auto uv = std::make_shared<UvTexture>();
  BSDFContext ctx;
  ctx.uv = Vec2(0.2f, 0.7f);
  Vec3 wo = dir(30, 0), wi = dir(40, 180);
  RGB fd = make_diffuse(uv)->f(ctx, wo, wi);
  EXPECT_NEAR(fd.r, 0.2f / kPi, 1e-6f);
  EXPECT_NEAR(fd.g, 0.7f / kPi, 1e-6f);
  EXPECT_NEAR(make_diffuse(uv)->albedo(ctx).g, 0.7f, 1e-6f);
  BSDFSample s = make_conductor(RGB(0.f), RGB(1.f), uv)->sample(ctx, wo, 0.5f, {0.5f, 0.5f});
  EXPECT_NEAR(s.weight.r, 0.2f, 1e-5f);
  EXPECT_NEAR(s.weight.g, 0.7f, 1e-5f);
  // Ratios between channels follow the texture for the other textured BSDFs too.
  RGB fp = make_principled(uv, 1.f, 0.5f, 0.5f)->f(ctx, wo, wi);
  EXPECT_GT(fp.g, fp.r);
  BSDFSample t = make_dielectric(1.5f, 1.f, C(1.f), uv)->sample(ctx, wo, 0.9999f, {});
  EXPECT_NEAR(t.weight.g / t.weight.r, 3.5f, 1e-4f);
}

TEST(BsdfErrors, BadParametersAreReported) {
  EXPECT_THROW(make_diffuse(nullptr), Error);
  EXPECT_THROW(make_twosided(nullptr), Error);
  EXPECT_THROW(make_phong(C(0.5f), C(0.5f), -1.f), Error);
  EXPECT_THROW(make_rough_conductor(MicrofacetType::GGX, -0.1f, 0.1f, RGB(0.f), RGB(1.f), C(1.f)), Error);
  EXPECT_THROW(make_rough_conductor(MicrofacetType::GGX, NAN, 0.1f, RGB(0.f), RGB(1.f), C(1.f)), Error);
  EXPECT_THROW(make_conductor(RGB(-1.f), RGB(1.f), C(1.f)), Error);
  EXPECT_THROW(make_dielectric(-1.5f, 1.f, C(1.f), C(1.f)), Error);
  EXPECT_THROW(make_thin_dielectric(1.5f, 0.f, C(1.f), C(1.f)), Error);
  EXPECT_THROW(make_plastic(1.5f, 1.f, C(0.5f), nullptr, false), Error);
  EXPECT_THROW(make_rough_plastic(MicrofacetType::Beckmann, 0.1f, 1.5f, NAN, C(0.5f), C(1.f), false), Error);
  EXPECT_THROW(make_principled(C(0.5f), 1.5f, 0.5f, 0.5f), Error);
  EXPECT_THROW(make_principled(C(0.5f), 0.5f, -0.1f, 0.5f), Error);
  try {
    make_rough_conductor(MicrofacetType::GGX, -0.1f, 0.1f, RGB(0.f), RGB(1.f), C(1.f));
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("roughconductor"), std::string::npos) << e.what();
  }
}

TEST(BsdfStrings, PrintTypeAndParameters) {
  using MT = MicrofacetType;
  std::vector<std::pair<std::string, BSDFRef>> all = {
      {"Diffuse", make_diffuse(C(0.5f))},
      {"TwoSided", make_twosided(make_diffuse(C(0.5f)))},
      {"Phong", make_phong(C(0.5f), C(0.2f), 30.f)},
      {"Conductor", make_conductor(RGB(0.f), RGB(1.f), C(1.f))},
      {"RoughConductor", make_rough_conductor(MT::GGX, 0.1f, 0.2f, RGB(0.f), RGB(1.f), C(1.f))},
      {"Plastic", make_plastic(1.49f, 1.f, C(0.5f), C(1.f), false)},
      {"RoughPlastic", make_rough_plastic(MT::Beckmann, 0.1f, 1.49f, 1.f, C(0.5f), C(1.f), true)},
      {"Dielectric", make_dielectric(1.5f, 1.f, C(1.f), C(1.f))},
      {"ThinDielectric", make_thin_dielectric(1.5f, 1.f, C(1.f), C(1.f))},
      {"Principled", make_principled(C(0.5f), 0.f, 0.5f, 0.5f)},
  };
  for (auto& [type, b] : all) {
    std::string s = b->to_string();
    EXPECT_EQ(s.rfind(type + "[", 0), 0u) << s;
    EXPECT_NE(s.find("rgb("), std::string::npos) << s;
  }
  EXPECT_NE(all[4].second->to_string().find("alpha_v=0.2"), std::string::npos);
}

// BSDF::with_textures_at: at its uv the copy returns bitwise what the textured BSDF returns
// (f, pdf, sample), and BSDFs with constant textures return none.
TEST(BsdfTexturesAt, CopiesAtOneUvMatchTheTexturedBsdfBitwise) {
  using MT = MicrofacetType;
  std::vector<RGB> texels;
  PCG32 trng(3, 1);
  for (int i = 0; i < 16 * 16; ++i) texels.push_back(RGB(trng.next_float(), trng.next_float(), trng.next_float()));
  auto bitmap = [&](BitmapTexture::Filter f) {
    return TextureRef(std::make_shared<BitmapTexture>("test", 16, 16, texels, f, Transform()));
  };
  const TextureRef bl = bitmap(BitmapTexture::Filter::Bilinear), nn = bitmap(BitmapTexture::Filter::Nearest);
  const std::vector<std::pair<std::string, BSDFRef>> textured = {
      {"phong", make_phong(bl, nn, 30.f)},
      {"roughconductor", make_rough_conductor(MT::GGX, 0.2f, 0.3f, kGoldEta, kGoldK, bl)},
      {"plastic", make_plastic(1.5f, 1.f, bl, C(1.f), true)},
      {"roughplastic", make_rough_plastic(MT::GGX, 0.1f, 1.5f, 1.f, bl, nn, true)},
      {"principled", make_principled(nn, 0.745f, 0.5f, 0.5f)},
      {"twosided roughplastic", make_twosided(make_rough_plastic(MT::GGX, 0.1f, 1.5f, 1.f, bl, C(1.f), true))},
  };
  PCG32 rng(5, 2);
  int compared = 0;
  for (const auto& [name, b] : textured) {
    for (int k = 0; k < 50; ++k) {
      const BSDFContext ctx{Vec2(3.f * rng.next_float() - 1.f, 3.f * rng.next_float() - 1.f), TransportMode::Radiance};
      const BSDFRef at = b->with_textures_at(ctx);
      ASSERT_NE(at, nullptr) << name;
      for (int m = 0; m < 40; ++m) {
        const Vec3 wo = random_dir(rng), wi = random_dir(rng);
        const RGB fa = b->f(ctx, wo, wi), fb = at->f(ctx, wo, wi);
        EXPECT_TRUE(fa.r == fb.r && fa.g == fb.g && fa.b == fb.b) << name << " f";
        EXPECT_EQ(b->pdf(ctx, wo, wi), at->pdf(ctx, wo, wi)) << name;
        const float u1 = rng.next_float();
        const Vec2 u2(rng.next_float(), rng.next_float());
        const BSDFSample sa = b->sample(ctx, wo, u1, u2), sb = at->sample(ctx, wo, u1, u2);
        EXPECT_TRUE(sa.weight.r == sb.weight.r && sa.weight.g == sb.weight.g && sa.weight.b == sb.weight.b &&
                    sa.pdf == sb.pdf && sa.wi.x == sb.wi.x && sa.lobe == sb.lobe)
            << name << " sample";
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 6 * 50 * 40);
  for (const auto& [name, b] : reflection_bsdfs())
    EXPECT_EQ(b->with_textures_at(BSDFContext{}), nullptr) << name << ": constant textures need no copy";
}

}  // namespace
}  // namespace ml
