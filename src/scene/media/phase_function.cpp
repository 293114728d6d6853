#include "scene/media/phase_function.h"

#include <cmath>

#include <fmt/format.h>

#include "core/error.h"

namespace ml {

PhaseFunction::PhaseFunction(float g) : g_(g) {
  if (!(g > -1.f && g < 1.f)) fail("Henyey-Greenstein g = {} must lie in (-1, 1)", g);
}

float PhaseFunction::hg(float cos_theta) const {
  float denom = 1.f + g_ * g_ - 2.f * g_ * cos_theta;
  return kInv4Pi * (1.f - g_ * g_) / (denom * std::sqrt(std::max(denom, 1e-12f)));
}

float PhaseFunction::max_value() const { return hg(g_ >= 0.f ? 1.f : -1.f); }

PhaseSample PhaseFunction::sample(const Vec3& d_in, Vec2 u) const {
  // Inversion of the HG cosine CDF (pbrt-v4 SampleHenyeyGreenstein, in the propagation
  // convention); uniform cosine when g is ~0, where the formula loses all precision.
  float cos_theta;
  if (std::abs(g_) < 1e-3f) {
    cos_theta = 1.f - 2.f * u.x;
  } else {
    float s = (1.f - g_ * g_) / (1.f - g_ + 2.f * g_ * u.x);
    cos_theta = (1.f + g_ * g_ - s * s) / (2.f * g_);
  }
  cos_theta = std::clamp(cos_theta, -1.f, 1.f);
  float sin_theta = std::sqrt(std::max(0.f, 1.f - cos_theta * cos_theta));
  float phi = 2.f * kPi * u.y;
  Frame f = Frame::from_normal(d_in);
  PhaseSample s;
  s.d_out = normalize(f.to_world(Vec3(sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta)));
  s.p = s.pdf = hg(cos_theta);
  return s;
}

std::string PhaseFunction::to_string() const {
  return isotropic() ? std::string("isotropic") : fmt::format("hg (g {})", g_);
}

}  // namespace ml
