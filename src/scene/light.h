// The light interface. Two queries serve every integrator and every VPL generator:
//   sample_li: a point on the light seen from a receiver (next-event estimation), and
//   sample_le: a ray leaving the light with the flux it carries (light paths, §4.1 Eq. 6).
// Units as in Mitsuba: area `radiance`, point/spot `intensity`, directional `irradiance`,
// constant/envmap `radiance` arriving from the environment.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/color.h"
#include "core/transform.h"
#include "core/vec.h"

namespace ml {

enum class LightKind { Area, Point, Spot, Directional, Constant, Envmap };
const char* to_string(LightKind k);

struct LightSampleLi {
  Vec3 wi;                  // unit, from the receiver toward the light
  float dist = kInfinity;   // to the sampled point; infinite for directional and environment
  Vec3 p;                   // the point on the light (unset for infinite lights)
  Vec3 n;                   // its normal (zero for point-like and infinite lights)
  Vec3 ns;                  // area lights: the emitting (shading) normal there, for pdf_le_dir
  RGB L;                    // radiance arriving along -wi (point lights: intensity / dist^2)
  float pdf = 0;            // solid angle at the receiver; for delta lights the value 1
  bool delta = false;       // true for point, spot and directional lights: no MIS possible
  bool valid() const { return pdf > 0 && !L.is_black(); }
};

struct LightSampleLe {
  Vec3 p;                 // origin of the emitted ray
  Vec3 n;                 // surface normal at p (zero for point lights and infinite lights)
  Vec3 dir;               // unit direction of emission
  RGB weight;             // Le * |cos| / (pdf_pos * pdf_dir): the flux the ray carries
  float pdf_pos = 0, pdf_dir = 0;
  bool valid() const { return pdf_pos > 0 && pdf_dir > 0 && !weight.is_black(); }
};

// What a light was made from (the arguments of its make_*_light), for writers of scene files.
struct LightParams {
  LightKind kind = LightKind::Point;
  RGB value;                   // radiance (area, constant), intensity (point, spot), irradiance (directional)
  Vec3 position;               // point, spot
  Vec3 direction;              // spot: its axis; directional: the way the light travels
  float cutoff_deg = 0, beam_deg = 0;  // spot
  Transform world_from_light;  // envmap: its rotation
  int width = 0, height = 0;   // envmap texels, row 0 at local +y
  const std::vector<RGB>* texels = nullptr;
  float scale = 1.f;
};

class Light {
 public:
  virtual ~Light() = default;
  virtual LightKind kind() const = 0;
  // Called once the scene is complete: infinite lights need the scene's bounding sphere.
  virtual void preprocess(const Vec3& scene_center, float scene_radius) { (void)scene_center; (void)scene_radius; }

  virtual LightSampleLi sample_li(const Vec3& ref, Vec2 u) const = 0;
  // Solid-angle pdf of sample_li having produced direction wi from ref, hitting the light at
  // (p_light, n_light); infinite lights ignore p_light and n_light. Zero for delta lights.
  virtual float pdf_li(const Vec3& ref, const Vec3& wi, const Vec3& p_light, const Vec3& n_light) const = 0;

  // Area lights: radiance leaving a point with shading normal n along w (one-sided, Mitsuba).
  virtual RGB le(const Vec3& n, const Vec3& w) const { (void)n; (void)w; return RGB(0.f); }
  // Infinite lights: radiance arriving at the scene from direction -dir, i.e. seen along dir.
  virtual RGB le_infinite(const Vec3& dir) const { (void)dir; return RGB(0.f); }

  virtual LightSampleLe sample_le(Vec2 u_pos, Vec2 u_dir) const = 0;
  // The solid-angle density of sample_le's direction `dir` from an origin with emitting normal
  // n (LightSampleLe::n, LightSampleLi::ns); its position density is the one sample_li uses.
  // Empty for lights whose origins are not points of the light (directional, environment):
  // generators that weight light paths against connections to lights (camera VPLs) skip those.
  virtual std::optional<float> pdf_le_dir(const Vec3& n, const Vec3& dir) const {
    (void)n, (void)dir;
    return std::nullopt;
  }
  // Total emitted power (flux, W); the light sampler picks lights in proportion to it.
  virtual RGB power() const = 0;

  bool is_infinite() const { return kind() == LightKind::Directional || kind() == LightKind::Constant || kind() == LightKind::Envmap; }
  bool is_delta() const { return kind() == LightKind::Point || kind() == LightKind::Spot || kind() == LightKind::Directional; }
  virtual std::string to_string() const = 0;
  virtual LightParams params() const = 0;
};

using LightPtr = std::unique_ptr<Light>;


}  // namespace ml
