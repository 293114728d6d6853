// Material bounds of the BSDFs with Dirac lobes only: conductor, dielectric, thin dielectric.
#include "manylight/evaluate/material_bounds/bounds_detail.h"
#include "scene/bsdfs/conductor.h"
#include "scene/bsdfs/dielectric.h"
#include "scene/bsdfs/thin_dielectric.h"

namespace ml::material_bounds_detail {

namespace {

// Exact for f(), which is zero: a Dirac lobe is never reached through f(). The other bounds
// are the defaults, zero from max_f_cos.
class DeltaBounds : public BoundDefaults<DeltaBounds> {
 public:
  float max_f_cos(const BSDFContext&, const Vec3&) const { return 0.f; }
  float max_f(const BSDFContext&, const Vec3&) const { return 0.f; }  // f is zero: only delta lobes
};

}  // namespace

float bound(const Conductor&, const Query& q) { return answer(DeltaBounds{}, q); }
float bound(const Dielectric&, const Query& q) { return answer(DeltaBounds{}, q); }
float bound(const ThinDielectric&, const Query& q) { return answer(DeltaBounds{}, q); }

}  // namespace ml::material_bounds_detail
