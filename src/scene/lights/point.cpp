// Point light (Mitsuba `point`): isotropic radiant `intensity` I (W/sr) at `position`.
// sample_li: the one direction to the light, L = I / d^2, pdf 1 and delta (no MIS possible).
// sample_le: uniform direction over the sphere (Mitsuba point::sample_ray), pdf_pos = 1 (delta),
// pdf_dir = 1/(4 pi), so weight = I / pdf_dir = 4 pi I = power() for every ray.
#include <cmath>
#include <memory>

#include "core/error.h"
#include "core/sampling.h"
#include "scene/lights.h"

namespace ml {
namespace {

class PointLight final : public Light {
 public:
  PointLight(const Vec3& position, RGB intensity) : position_(position), intensity_(intensity) {
    if (!is_finite(position_)) fail("point light: position {} is not finite", ml::to_string(position));
    if (!intensity_.is_finite() || intensity_.has_negative())
      fail("point light at {}: intensity ({}, {}, {}) must be finite and non-negative", ml::to_string(position),
           intensity.r, intensity.g, intensity.b);
  }

  LightKind kind() const override { return LightKind::Point; }

  LightSampleLi sample_li(const Vec3& ref, Vec2 u) const override {
    (void)u;
    LightSampleLi s;
    Vec3 d = position_ - ref;
    float dist2 = dot(d, d);
    if (!(dist2 > 0.f) || !std::isfinite(dist2)) return s;
    s.dist = std::sqrt(dist2);
    s.wi = d / s.dist;
    s.p = position_;
    s.L = intensity_ / dist2;
    s.pdf = 1.f;
    s.delta = true;
    return s;
  }

  float pdf_li(const Vec3&, const Vec3&, const Vec3&, const Vec3&) const override { return 0.f; }

  LightSampleLe sample_le(Vec2 u_pos, Vec2 u_dir) const override {
    (void)u_pos;
    LightSampleLe s;
    s.p = position_;
    s.dir = square_to_uniform_sphere(u_dir);
    s.pdf_pos = 1.f;
    s.pdf_dir = uniform_sphere_pdf();
    s.weight = intensity_ * (4.f * kPi);
    return s;
  }

  std::optional<float> pdf_le_dir(const Vec3&, const Vec3&) const override { return uniform_sphere_pdf(); }

  RGB power() const override { return intensity_ * (4.f * kPi); }

  LightParams params() const override {
    LightParams p;
    p.kind = LightKind::Point;
    p.value = intensity_;
    p.position = position_;
    return p;
  }
  std::string to_string() const override {
    return fmt::format("point[position={}, intensity=({}, {}, {})]", ml::to_string(position_), intensity_.r,
                       intensity_.g, intensity_.b);
  }

 private:
  Vec3 position_;
  RGB intensity_;
};

}  // namespace

LightPtr make_point_light(const Vec3& position, RGB intensity) {
  return std::make_unique<PointLight>(position, intensity);
}

}  // namespace ml
