// Phase functions of participating media (§3: f_p takes the BSDF's place at medium vertices).
// Directions are world-space unit vectors of propagation: `d_in` is the direction the light or
// path travels before the scattering event, `d_out` after it, so that cos = dot(d_in, d_out) = 1
// is forward scattering. Henyey-Greenstein (1941) with asymmetry g in (-1, 1); g = 0 is the
// isotropic phase function 1 / (4 pi). p() is normalised over the sphere of d_out and symmetric
// in its arguments (reciprocal), so light paths and camera paths use it alike.
#pragma once
#include <string>

#include "core/vec.h"

namespace ml {

struct PhaseSample {
  Vec3 d_out;
  float p = 0;    // phase function value (= pdf: the sampling is exact)
  float pdf = 0;  // solid angle
  bool valid() const { return pdf > 0; }
};

class PhaseFunction {
 public:
  // Throws ml::Error when g is not in (-1, 1).
  explicit PhaseFunction(float g = 0.f);
  float g() const { return g_; }
  bool isotropic() const { return g_ == 0.f; }
  float p(const Vec3& d_in, const Vec3& d_out) const { return hg(dot(d_in, d_out)); }
  float pdf(const Vec3& d_in, const Vec3& d_out) const { return p(d_in, d_out); }
  PhaseSample sample(const Vec3& d_in, Vec2 u) const;
  // The largest value p() takes (at cos = 1 for g > 0): a bound for many-light cluster bounds.
  float max_value() const;
  std::string to_string() const;

 private:
  float hg(float cos_theta) const;
  float g_;
};

}  // namespace ml
