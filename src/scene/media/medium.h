// Participating media (§3): absorption sigma_a and scattering sigma_s coefficients (per unit of
// scene length, RGB), a phase function, and a majorant: a bound on sigma_t = sigma_a + sigma_s
// over a ray's overlap with the medium, which delta and ratio tracking sample against
// (render/transmittance.h). A medium fills the space a shape's `interior`/`exterior` (or the
// sensor's `medium`) gives it; it has no extent of its own, except that a grid medium is empty
// outside its grid's box.
#pragma once
#include <memory>
#include <string>

#include "core/color.h"
#include "core/ray.h"
#include "core/vec.h"
#include "scene/media/phase_function.h"

namespace ml {

struct MediumProperties {
  RGB sigma_a, sigma_s;
  RGB sigma_t() const { return sigma_a + sigma_s; }
};

// The part [t0, t1) of a ray where a medium can be non-empty, with a majorant valid there.
struct MajorantSegment {
  float t0 = 0, t1 = 0;
  RGB sigma_maj;
  bool empty() const { return !(t1 > t0); }
};

class Medium {
 public:
  explicit Medium(PhaseFunction phase) : phase_(phase) {}
  virtual ~Medium() = default;
  // Constant coefficients everywhere: transmittance is exp(-sigma_t d) in closed form.
  virtual bool homogeneous() const = 0;
  virtual MediumProperties at(const Vec3& p) const = 0;
  // The majorant over ray(t) for t in [tmin, tmax) (clipped to where the medium is non-empty).
  virtual MajorantSegment majorant(const Ray& ray, float tmin, float tmax) const = 0;
  const PhaseFunction& phase() const { return phase_; }
  virtual std::string to_string() const = 0;

 private:
  PhaseFunction phase_;
};

using MediumRef = std::shared_ptr<const Medium>;

class HomogeneousMedium final : public Medium {
 public:
  // Throws ml::Error for negative or non-finite coefficients.
  HomogeneousMedium(RGB sigma_a, RGB sigma_s, PhaseFunction phase);
  bool homogeneous() const override { return true; }
  MediumProperties at(const Vec3&) const override { return props_; }
  MajorantSegment majorant(const Ray&, float tmin, float tmax) const override {
    return {tmin, tmax, props_.sigma_t()};
  }
  std::string to_string() const override;

 private:
  MediumProperties props_;
};

}  // namespace ml
