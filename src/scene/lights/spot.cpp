// Spot light (Mitsuba `spot`): radiant `intensity` I (W/sr) at the origin of world_from_light,
// looking along its local +z. Mitsuba 3's falloff: full intensity inside beam_width, a ramp
// linear in the angle theta from 1 at beam_width to 0 at cutoff_angle, nothing beyond:
//   f(theta) = 1 (theta <= beam),  (cutoff - theta) / (cutoff - beam) (beam < theta < cutoff),  0.
// Only the position and the axis of world_from_light matter (the profile is rotationally
// symmetric); scale or shear in the transform does not distort the cone.
// sample_le samples the cone of cutoff_angle uniformly (Mitsuba spot::sample_ray), weight
// I f / pdf_dir. power() integrates f over the sphere in closed form:
//   Phi = 2 pi I [1 - (sin c - sin b) / (c - b)]   (-> 2 pi I (1 - cos c) as b -> c).
#include <algorithm>
#include <cmath>
#include <memory>

#include "core/error.h"
#include "core/sampling.h"
#include "scene/lights.h"

namespace ml {
namespace {

class SpotLight final : public Light {
 public:
  SpotLight(const Transform& world_from_light, RGB intensity, float cutoff_deg, float beam_deg)
      : intensity_(intensity), cutoff_deg_(cutoff_deg), beam_deg_(beam_deg) {
    position_ = world_from_light.point(Vec3(0.f));
    Vec3 axis = world_from_light.vector(Vec3(0, 0, 1));
    if (!is_finite(position_)) fail("spot light: position {} is not finite", ml::to_string(position_));
    float len = length(axis);
    if (!(len > 0.f) || !std::isfinite(len))
      fail("spot light at {}: to_world maps +z to {}, which gives no direction", ml::to_string(position_),
           ml::to_string(axis));
    frame_ = Frame::from_normal(axis / len);
    if (!intensity_.is_finite() || intensity_.has_negative())
      fail("spot light at {}: intensity ({}, {}, {}) must be finite and non-negative", ml::to_string(position_),
           intensity.r, intensity.g, intensity.b);
    if (!(cutoff_deg > 0.f && cutoff_deg <= 180.f))
      fail("spot light at {}: cutoff_angle {} must be in (0, 180] degrees", ml::to_string(position_), cutoff_deg);
    if (!(beam_deg >= 0.f && beam_deg <= cutoff_deg))
      fail("spot light at {}: beam_width {} must be in [0, cutoff_angle = {}] degrees", ml::to_string(position_),
           beam_deg, cutoff_deg);
    cutoff_ = cutoff_deg * (kPi / 180.f);
    beam_ = beam_deg * (kPi / 180.f);
    cos_cutoff_ = std::cos(cutoff_);
    cos_beam_ = std::cos(beam_);
    // 1 - (sin c - sin b)/(c - b) = 1 - cos(m) sin(h)/h with m = (c+b)/2, h = (c-b)/2: stable as b -> c.
    double c = double(cutoff_), b = double(beam_), m = 0.5 * (c + b), h = 0.5 * (c - b);
    double sinc = h > 1e-8 ? std::sin(h) / h : 1.0;
    solid_angle_ = float(2.0 * double(kPi) * (1.0 - std::cos(m) * sinc));
  }

  LightKind kind() const override { return LightKind::Spot; }

  // Fraction of the peak intensity sent along unit world direction w.
  float falloff(const Vec3& w) const {
    float cos_theta = dot(w, frame_.n);
    if (!(cos_theta > cos_cutoff_)) return 0.f;
    if (cos_theta >= cos_beam_) return 1.f;
    float theta = std::acos(std::clamp(cos_theta, -1.f, 1.f));
    return std::clamp((cutoff_ - theta) / (cutoff_ - beam_), 0.f, 1.f);
  }

  LightSampleLi sample_li(const Vec3& ref, Vec2 u) const override {
    (void)u;
    LightSampleLi s;
    Vec3 d = position_ - ref;
    float dist2 = dot(d, d);
    if (!(dist2 > 0.f) || !std::isfinite(dist2)) return s;
    s.dist = std::sqrt(dist2);
    s.wi = d / s.dist;
    s.p = position_;
    s.L = intensity_ * (falloff(-s.wi) / dist2);
    s.pdf = 1.f;
    s.delta = true;
    return s;
  }

  float pdf_li(const Vec3&, const Vec3&, const Vec3&, const Vec3&) const override { return 0.f; }

  LightSampleLe sample_le(Vec2 u_pos, Vec2 u_dir) const override {
    (void)u_pos;
    LightSampleLe s;
    Vec3 local = square_to_uniform_cone(u_dir, cos_cutoff_);
    s.p = position_;
    s.dir = normalize(frame_.to_world(local));
    s.pdf_pos = 1.f;
    s.pdf_dir = uniform_cone_pdf(cos_cutoff_);
    s.weight = intensity_ * (falloff(s.dir) / s.pdf_dir);
    return s;
  }

  std::optional<float> pdf_le_dir(const Vec3&, const Vec3& dir) const override {
    return dot(frame_.n, dir) >= cos_cutoff_ ? uniform_cone_pdf(cos_cutoff_) : 0.f;
  }

  RGB power() const override { return intensity_ * solid_angle_; }

  LightParams params() const override {
    LightParams p;
    p.kind = LightKind::Spot;
    p.value = intensity_;
    p.position = position_;
    p.direction = frame_.n;
    p.cutoff_deg = cutoff_deg_;
    p.beam_deg = beam_deg_;
    return p;
  }
  std::string to_string() const override {
    return fmt::format("spot[position={}, direction={}, intensity=({}, {}, {}), cutoff_angle={}, beam_width={}]",
                       ml::to_string(position_), ml::to_string(frame_.n), intensity_.r, intensity_.g, intensity_.b,
                       cutoff_deg_, beam_deg_);
  }

 private:
  Vec3 position_;
  Frame frame_;  // n = the spot's axis in world space
  RGB intensity_;
  float cutoff_deg_, beam_deg_;
  float cutoff_ = 0, beam_ = 0, cos_cutoff_ = 1, cos_beam_ = 1;
  float solid_angle_ = 0;  // integral of the falloff over the sphere
};

}  // namespace

LightPtr make_spot_light(const Transform& world_from_light, RGB intensity, float cutoff_angle_deg,
                         float beam_width_deg) {
  return std::make_unique<SpotLight>(world_from_light, intensity, cutoff_angle_deg, beam_width_deg);
}

}  // namespace ml
