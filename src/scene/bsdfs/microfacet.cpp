// Microfacet distributions; see microfacet.h for the conventions and sources.
#include "scene/bsdfs/microfacet.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/error.h"
#include "scene/bsdfs/fresnel.h"

namespace ml {

namespace {

constexpr double kSqrtPi = 1.77245385090551602730;
constexpr double kPiD = 3.14159265358979323846;

// Visible-slope sample of the unit-roughness Beckmann distribution seen from a direction with
// cos(theta) = cos_theta_i, azimuth along +x (Heitz & d'Eon 2014, sample11; Jakob's improved
// initial guess and safeguarded Newton iteration on the slope CDF in the erf domain).
void beckmann_sample11(double cos_theta_i, double u1, double u2, double* slope_x, double* slope_y) {
  if (cos_theta_i > 0.99999) {
    // Normal incidence: the visible slopes are the slopes, an isotropic Gaussian.
    double r = std::sqrt(-std::log(std::max(1.0 - u1, 1e-300)));
    double phi = 2 * kPiD * u2;
    *slope_x = r * std::cos(phi);
    *slope_y = r * std::sin(phi);
    return;
  }
  double sin_theta_i = std::sqrt(std::max(0.0, 1 - cos_theta_i * cos_theta_i));
  double tan_theta_i = sin_theta_i / cos_theta_i, cot_theta_i = 1 / tan_theta_i;
  // The CDF of slope_x is C(x) = c (1 + erf(x) + tan exp(-x^2) / sqrt(pi)) on (-inf, cot],
  // with density c 2 / sqrt(pi) exp(-x^2) (1 - x tan). Jakob's fitted initial guess (in the erf
  // domain), then Newton on x with a bisection fallback: each step costs one erf and one exp.
  u1 = std::clamp(u1, 1e-9, 1 - 1e-9);
  double hi_b = std::erf(cot_theta_i);
  double theta_i = std::acos(cos_theta_i);
  double fit = 1 + theta_i * (-0.876 + theta_i * (0.4265 - 0.0594 * theta_i));
  double c = 1 / (1 + hi_b + tan_theta_i * std::exp(-cot_theta_i * cot_theta_i) / kSqrtPi);
  double x = erfinv(std::clamp(hi_b - (1 + hi_b) * std::pow(1 - u1, fit), -1 + 1e-15, 1 - 1e-15));
  // C(-8) < 1e-27 (1 + tan) and C(cot) = 1 bracket the root for any u1 >= 1e-9.
  double lo = -8, hi = cot_theta_i;
  for (int it = 0; it < 64; ++it) {
    if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
    double e = std::exp(-x * x);
    double value = c * (1 + std::erf(x) + tan_theta_i * e / kSqrtPi) - u1;
    if (std::abs(value) < 1e-9) break;
    if (value > 0) hi = x; else lo = x;
    double derivative = c * (2 / kSqrtPi) * e * (1 - x * tan_theta_i);
    x = derivative > 0 ? x - value / derivative : 0.5 * (lo + hi);
    if (hi - lo < 1e-12) break;
  }
  *slope_x = x;
  *slope_y = erfinv(2 * std::clamp(u2, 1e-9, 1 - 1e-9) - 1);
}

}  // namespace

double erfinv(double y) {
  if (y <= -1) return -INFINITY;
  if (y >= 1) return INFINITY;
  // Giles, "Approximating the erfinv function" (GPU Computing Gems), single precision.
  double w = -std::log((1 - y) * (1 + y)), p;
  if (w < 5) {
    w -= 2.5;
    p = 2.81022636e-08;
    p = 3.43273939e-07 + p * w;
    p = -3.5233877e-06 + p * w;
    p = -4.39150654e-06 + p * w;
    p = 0.00021858087 + p * w;
    p = -0.00125372503 + p * w;
    p = -0.00417768164 + p * w;
    p = 0.246640727 + p * w;
    p = 1.50140941 + p * w;
  } else {
    w = std::sqrt(w) - 3;
    p = -0.000200214257;
    p = 0.000100950558 + p * w;
    p = 0.00134934322 + p * w;
    p = -0.00367342844 + p * w;
    p = 0.00573950773 + p * w;
    p = -0.0076224613 + p * w;
    p = 0.00943887047 + p * w;
    p = 1.00167406 + p * w;
    p = 2.83297682 + p * w;
  }
  double x = p * y;
  // Newton on erf(x) - y = 0 brings the guess to double precision.
  for (int i = 0; i < 2; ++i) {
    double d = 2 / kSqrtPi * std::exp(-x * x);
    if (!(d > 0)) break;
    x -= (std::erf(x) - y) / d;
  }
  return x;
}

Microfacet::Microfacet(MicrofacetType type, float alpha_u, float alpha_v) : type_(type) {
  if (!(alpha_u >= 0.f) || !(alpha_v >= 0.f) || !std::isfinite(alpha_u) || !std::isfinite(alpha_v))
    fail("microfacet roughness must be finite and non-negative (alpha_u = {}, alpha_v = {})", alpha_u, alpha_v);
  ax_ = std::max(alpha_u, 1e-4f);
  ay_ = std::max(alpha_v, 1e-4f);
  // sup G1(c) / c on a geometric grid of c: on [c_i, c_i+1] it is at most G1(c_i+1) / c_i (G1
  // grows with c). Below the grid, c (1 + Lambda) >= alpha s / 2 (GGX) or
  // alpha s exp(-a^2) / (2 sqrt(pi)) (Beckmann, a = c / (alpha s)), from Lambda's formulas.
  const double amin = std::min(ax_, ay_), c0 = 1e-4, s0 = std::sqrt(1 - c0 * c0), a0 = c0 / (amin * s0);
  double best = type_ == MicrofacetType::GGX ? 2 / (amin * s0) : 2 * kSqrtPi * std::exp(a0 * a0) / (amin * s0);
  for (double c = c0; c < 1;) {
    const double next = std::min(1.0, c * 1.01);
    best = std::max(best, double(max_G1_below(float(next))) / c);
    c = next;
  }
  max_g1_over_cos_ = float(best * (1 + 1e-4));
}

float Microfacet::max_G1_below(float cos_max) const {
  if (cos_max >= 1.f) return 1.f;
  if (!(cos_max > 0.f)) return 0.f;
  const float s = std::sqrt(std::max(0.f, 1.f - cos_max * cos_max));
  const Vec3 w = ax_ <= ay_ ? Vec3(s, 0.f, cos_max) : Vec3(0.f, s, cos_max);
  const float l = lambda(w);
  return std::isfinite(l) ? std::min(1.f, (1.f + 1e-5f) / (1.f + l)) : 0.f;
}

float grazing_half_angle(float cos_o, float cos_max) {
  const float diff = std::acos(std::clamp(cos_max, -1.f, 1.f)) - std::acos(std::clamp(cos_o, -1.f, 1.f));
  return std::max(0.f, 0.5f * diff * (1.f - 1e-4f));
}

float Microfacet::D(const Vec3& m) const {
  if (m.z <= 0.f) return 0.f;
  const double x = m.x / double(ax_), y = m.y / double(ay_), z2 = double(m.z) * m.z;
  const double norm = kPiD * ax_ * ay_;
  if (type_ == MicrofacetType::GGX) {
    // 1 / (pi ax ay cos^4 (1 + tan^2 (cos^2 phi / ax^2 + sin^2 phi / ay^2))^2), written so that
    // it needs no division by cos for a unit m.
    const double s = x * x + y * y + z2;
    return float(1.0 / (norm * s * s));
  }
  const double t = (x * x + y * y) / z2;  // tan^2 scaled by the anisotropic roughness
  return float(std::exp(-t) / (norm * z2 * z2));
}

float Microfacet::lambda(const Vec3& w) const {
  // alpha^2 tan^2(theta) of the projected roughness along w's azimuth.
  const double xy = double(ax_ * w.x) * (ax_ * w.x) + double(ay_ * w.y) * (ay_ * w.y);
  if (xy == 0.0) return 0.f;
  const double z2 = double(w.z) * w.z;
  if (z2 == 0.0) return INFINITY;
  if (type_ == MicrofacetType::GGX) return float(0.5 * (-1 + std::sqrt(1 + xy / z2)));
  // Beckmann: a = 1 / (alpha tan(theta)).
  const double a = std::abs(double(w.z)) / std::sqrt(xy);
  if (a > 26) return 0.f;  // erf(a) = 1 and exp(-a^2) underflow: no masking
  return float(0.5 * (std::erf(a) - 1) + std::exp(-a * a) / (2 * a * kSqrtPi));
}

float Microfacet::G1(const Vec3& w, const Vec3& m) const {
  // Back-facing microfacets (w on the other side of m than of the surface) are not seen.
  if (dot(w, m) * w.z <= 0.f) return 0.f;
  float l = lambda(w);
  return std::isfinite(l) ? 1.f / (1.f + l) : 0.f;
}

Vec3 Microfacet::sample_visible(const Vec3& wo, Vec2 u) const {
  if (type_ == MicrofacetType::GGX) {
    // Heitz 2018, Listing 1: stretch wo to the unit-roughness configuration, sample the
    // projected hemisphere as a disk warped by the visible fraction, and unstretch.
    const Vec3 vh = normalize(Vec3(ax_ * wo.x, ay_ * wo.y, wo.z));
    const float lensq = vh.x * vh.x + vh.y * vh.y;
    const Vec3 t1 = lensq > 0.f ? Vec3(-vh.y, vh.x, 0.f) / std::sqrt(lensq) : Vec3(1.f, 0.f, 0.f);
    const Vec3 t2 = cross(vh, t1);
    const float r = std::sqrt(u.x), phi = 2.f * kPi * u.y;
    const float p1 = r * std::cos(phi);
    float p2 = r * std::sin(phi);
    const float s = 0.5f * (1.f + vh.z);
    p2 = (1.f - s) * std::sqrt(std::max(0.f, 1.f - p1 * p1)) + s * p2;
    const Vec3 nh = t1 * p1 + t2 * p2 + vh * std::sqrt(std::max(0.f, 1.f - p1 * p1 - p2 * p2));
    return normalize(Vec3(ax_ * nh.x, ay_ * nh.y, std::max(1e-7f, nh.z)));
  }
  // Beckmann (Heitz & d'Eon 2014, Sec. 4): stretch, sample unit-roughness slopes, rotate to
  // wo's azimuth, unstretch, and turn the slope back into a normal.
  const double sx = double(ax_) * wo.x, sy = double(ay_) * wo.y, sz = wo.z;
  const double len = std::sqrt(sx * sx + sy * sy + sz * sz);
  const double cos_theta = sz / len, sin_theta_len = std::sqrt(sx * sx + sy * sy);
  const double cos_phi = sin_theta_len > 0 ? sx / sin_theta_len : 1, sin_phi = sin_theta_len > 0 ? sy / sin_theta_len : 0;
  double slope_x, slope_y;
  beckmann_sample11(cos_theta, u.x, u.y, &slope_x, &slope_y);
  const double tmp = cos_phi * slope_x - sin_phi * slope_y;
  slope_y = sin_phi * slope_x + cos_phi * slope_y;
  slope_x = tmp * ax_;
  slope_y *= ay_;
  const double n = std::sqrt(slope_x * slope_x + slope_y * slope_y + 1);
  if (!std::isfinite(n)) return Vec3(0.f, 0.f, 1.f);
  return Vec3(float(-slope_x / n), float(-slope_y / n), float(1 / n));
}

float Microfacet::pdf_visible(const Vec3& wo, const Vec3& m) const {
  if (wo.z <= 0.f) return 0.f;
  const float c = dot(wo, m);
  if (c <= 0.f) return 0.f;
  return G1(wo, m) * c * D(m) / wo.z;
}

float Microfacet::max_D() const {
  // With k = 1 / alpha_max^2 the smallest curvature, D along that azimuth as a function of
  // t = tan^2 is (GGX) 1 / (cos^4 (1 + t k)^2) = (1 + t)^2 / (1 + t k)^2 and (Beckmann)
  // (1 + t)^2 exp(-t k), both times 1 / (pi ax ay). GGX peaks at t = 0 if k >= 1, else at
  // grazing (value 1 / k^2); Beckmann peaks at t = 2 / k - 1 when k < 2.
  const double amax = std::max(ax_, ay_), k = 1 / (amax * amax);
  const double norm = 1 / (kPiD * ax_ * ay_);
  if (type_ == MicrofacetType::GGX) return float(norm * (k >= 1 ? 1 : 1 / (k * k)));
  if (k >= 2) return float(norm);
  const double t = 2 / k - 1;
  return float(norm * (1 + t) * (1 + t) * std::exp(-t * k));
}

float Microfacet::max_D_beyond(float theta_h) const {
  if (!(theta_h > 0.f)) return max_D();
  if (theta_h >= 0.5f * kPi) return 0.f;
  // As max_D: along the azimuth of smallest curvature k, as a function of t = tan^2 >= t0.
  const double amax = std::max(ax_, ay_), k = 1 / (amax * amax);
  const double norm = 1 / (kPiD * ax_ * ay_);
  const double tn = std::tan(double(theta_h)), t0 = tn * tn;
  auto ggx = [&](double t) { return norm * (1 + t) * (1 + t) / ((1 + t * k) * (1 + t * k)); };
  auto beckmann = [&](double t) { return norm * (1 + t) * (1 + t) * std::exp(-t * k); };
  double v;
  if (type_ == MicrofacetType::GGX) {
    v = k >= 1 ? ggx(t0) : norm / (k * k);  // falls with t when k >= 1, else rises to grazing
  } else {
    const double peak = k >= 2 ? 0.0 : 2 / k - 1;  // the one maximum of (1 + t)^2 exp(-t k)
    v = beckmann(std::max(t0, peak));
  }
  return float(v * (1 + 1e-5));  // rounding slack: a bound
}

std::string Microfacet::to_string() const {
  return fmt::format("{}(alpha_u={}, alpha_v={})", type_ == MicrofacetType::GGX ? "ggx" : "beckmann", ax_, ay_);
}

float microfacet_dielectric_albedo(const Microfacet& distr, float mu, float eta, int res) {
  mu = std::clamp(mu, 1e-6f, 1.f);
  const Vec3 wo(std::sqrt(1.f - mu * mu), 0.f, mu);
  // The estimator F(wo . m) G1(wi, m) with m ~ D_wo is exact in expectation: f cos / pdf for
  // the lobe F D G / (4 cos_o cos_i) and the pdf D_wo / (4 wo . m).
  double sum = 0;
  for (int i = 0; i < res; ++i)
    for (int j = 0; j < res; ++j) {
      Vec2 u((i + 0.5f) / res, (j + 0.5f) / res);
      Vec3 m = distr.sample_visible(wo, u);
      Vec3 wi = reflect(wo, m);
      if (wi.z <= 0.f) continue;
      sum += double(fresnel_dielectric(dot(wo, m), eta)) * distr.G1(wi, m);
    }
  return float(sum / (double(res) * res));
}

}  // namespace ml
