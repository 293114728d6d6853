#include "scene/media/grid_medium.h"

#include <fmt/format.h>

#include "core/error.h"

namespace ml {

GridMedium::GridMedium(GridVolume density, RGB scale, RGB albedo, PhaseFunction phase)
    : Medium(phase), density_(std::move(density)), scale_(scale), albedo_(albedo) {
  if (scale.has_negative() || !scale.is_finite()) fail("a heterogeneous medium's scale must be finite and >= 0");
  if (albedo.has_negative() || albedo.max_component() > 1.f) fail("a medium's albedo must lie in [0, 1]");
  sigma_maj_ = density_.max_value() * scale_;
}

MediumProperties GridMedium::at(const Vec3& p) const {
  RGB sigma_t = density_.lookup(p) * scale_;
  return {sigma_t * (RGB(1.f) - albedo_), sigma_t * albedo_};
}

MajorantSegment GridMedium::majorant(const Ray& ray, float tmin, float tmax) const {
  MajorantSegment s{tmin, tmax, sigma_maj_};
  if (!density_.clip(ray.o, ray.d, &s.t0, &s.t1)) s.t1 = s.t0;  // misses the box: empty
  return s;
}

std::string GridMedium::to_string() const {
  return fmt::format("heterogeneous medium ({}, scale {} {} {}, albedo {} {} {}, phase {})", density_.to_string(),
                     scale_.r, scale_.g, scale_.b, albedo_.r, albedo_.g, albedo_.b, phase().to_string());
}

}  // namespace ml
