// Distant directional light (Mitsuba `directional`): light travelling along `direction` with
// `irradiance` E (W/m^2) on a plane perpendicular to it.
// sample_li: the one direction -direction, L = E, pdf 1 and delta.
// sample_le (Mitsuba directional::sample_ray): the origin uniform on the disk of the scene's
// bounding-sphere radius r, perpendicular to the direction and one radius up-beam of the centre,
// so that every ray crosses the scene; pdf_pos = 1/(pi r^2), pdf_dir = 1 (delta), and
// weight = E pi r^2 = power(), the flux through that disk.
#include <cmath>
#include <memory>

#include "core/error.h"
#include "core/sampling.h"
#include "scene/lights.h"

namespace ml {
namespace {

class DirectionalLight final : public Light {
 public:
  DirectionalLight(const Vec3& direction, RGB irradiance) : irradiance_(irradiance) {
    float len = length(direction);
    if (!(len > 0.f) || !std::isfinite(len))
      fail("directional light: direction {} must be finite and non-zero", ml::to_string(direction));
    frame_ = Frame::from_normal(direction / len);
    if (!irradiance_.is_finite() || irradiance_.has_negative())
      fail("directional light along {}: irradiance ({}, {}, {}) must be finite and non-negative",
           ml::to_string(frame_.n), irradiance.r, irradiance.g, irradiance.b);
  }

  LightKind kind() const override { return LightKind::Directional; }

  void preprocess(const Vec3& scene_center, float scene_radius) override {
    if (!is_finite(scene_center) || !(scene_radius > 0.f) || !std::isfinite(scene_radius))
      fail("directional light: scene bounding sphere (centre {}, radius {}) is not usable",
           ml::to_string(scene_center), scene_radius);
    center_ = scene_center;
    radius_ = scene_radius;
  }

  LightSampleLi sample_li(const Vec3& ref, Vec2 u) const override {
    (void)ref;
    (void)u;
    LightSampleLi s;
    s.wi = -frame_.n;
    s.L = irradiance_;
    s.pdf = 1.f;
    s.delta = true;
    return s;
  }

  float pdf_li(const Vec3&, const Vec3&, const Vec3&, const Vec3&) const override { return 0.f; }

  LightSampleLe sample_le(Vec2 u_pos, Vec2 u_dir) const override {
    (void)u_dir;
    LightSampleLe s;
    Vec2 d = square_to_concentric_disk(u_pos);
    s.p = center_ + (frame_.to_world(Vec3(d.x, d.y, 0.f)) - frame_.n) * radius_;
    s.dir = frame_.n;
    s.pdf_pos = 1.f / (kPi * radius_ * radius_);
    s.pdf_dir = 1.f;
    s.weight = power();
    return s;
  }

  RGB power() const override { return irradiance_ * (kPi * radius_ * radius_); }

  LightParams params() const override {
    LightParams p;
    p.kind = LightKind::Directional;
    p.value = irradiance_;
    p.direction = frame_.n;
    return p;
  }
  std::string to_string() const override {
    return fmt::format("directional[direction={}, irradiance=({}, {}, {}), bsphere=({}, {})]",
                       ml::to_string(frame_.n), irradiance_.r, irradiance_.g, irradiance_.b, ml::to_string(center_),
                       radius_);
  }

 private:
  Frame frame_;  // n = the direction the light travels
  RGB irradiance_;
  // Mitsuba's default until the scene is known: the unit sphere at the origin.
  Vec3 center_{0.f, 0.f, 0.f};
  float radius_ = 1.f;
};

}  // namespace

LightPtr make_directional_light(const Vec3& direction, RGB irradiance) {
  return std::make_unique<DirectionalLight>(direction, irradiance);
}

}  // namespace ml
