// Constant environment (Mitsuba `constant`): the same `radiance` L arrives from every direction.
// sample_li: uniform over the sphere (no normal is known at the receiver), pdf 1/(4 pi).
// sample_le (Mitsuba constant::sample_ray): origin uniform on the scene's bounding sphere
// (pdf_pos = 1/(4 pi r^2)), direction cosine-weighted around the inward normal
// (pdf_dir = cos/pi), so weight = L cos / (pdf_pos pdf_dir) = 4 pi^2 r^2 L for every ray.
// power() is that flux into the bounding sphere, 4 pi^2 r^2 L; pbrt-v4's
// UniformInfiniteLight::Phi writes the same value as 4 pi * pi r^2 * L.
#include <cmath>
#include <memory>

#include "core/error.h"
#include "core/sampling.h"
#include "scene/lights.h"

namespace ml {
namespace {

class ConstantLight final : public Light {
 public:
  explicit ConstantLight(RGB radiance) : radiance_(radiance) {
    if (!radiance_.is_finite() || radiance_.has_negative())
      fail("constant light: radiance ({}, {}, {}) must be finite and non-negative", radiance.r, radiance.g,
           radiance.b);
  }

  LightKind kind() const override { return LightKind::Constant; }

  void preprocess(const Vec3& scene_center, float scene_radius) override {
    if (!is_finite(scene_center) || !(scene_radius > 0.f) || !std::isfinite(scene_radius))
      fail("constant light: scene bounding sphere (centre {}, radius {}) is not usable", ml::to_string(scene_center),
           scene_radius);
    center_ = scene_center;
    radius_ = scene_radius;
  }

  LightSampleLi sample_li(const Vec3& ref, Vec2 u) const override {
    (void)ref;
    LightSampleLi s;
    s.wi = square_to_uniform_sphere(u);
    s.L = radiance_;
    s.pdf = uniform_sphere_pdf();
    return s;
  }

  float pdf_li(const Vec3&, const Vec3&, const Vec3&, const Vec3&) const override { return uniform_sphere_pdf(); }

  RGB le_infinite(const Vec3& dir) const override {
    (void)dir;
    return radiance_;
  }

  LightSampleLe sample_le(Vec2 u_pos, Vec2 u_dir) const override {
    LightSampleLe s;
    Vec3 out = square_to_uniform_sphere(u_pos);
    Vec3 local = square_to_cosine_hemisphere(u_dir);
    s.p = center_ + out * radius_;
    s.dir = normalize(Frame::from_normal(-out).to_world(local));
    s.pdf_pos = 1.f / (4.f * kPi * radius_ * radius_);
    s.pdf_dir = cosine_hemisphere_pdf(local);
    s.weight = power();  // = L cos / (pdf_pos pdf_dir) exactly, without the rounding of cos/cos
    return s;
  }

  RGB power() const override { return radiance_ * (4.f * kPi * kPi * radius_ * radius_); }

  LightParams params() const override {
    LightParams p;
    p.kind = LightKind::Constant;
    p.value = radiance_;
    return p;
  }
  std::string to_string() const override {
    return fmt::format("constant[radiance=({}, {}, {}), bsphere=({}, {})]", radiance_.r, radiance_.g, radiance_.b,
                       ml::to_string(center_), radius_);
  }

 private:
  RGB radiance_;
  // Mitsuba's default until the scene is known: the unit sphere at the origin.
  Vec3 center_{0.f, 0.f, 0.f};
  float radius_ = 1.f;
};

}  // namespace

LightPtr make_constant_light(RGB radiance) { return std::make_unique<ConstantLight>(radiance); }

}  // namespace ml
