// A heterogeneous medium: sigma_t(p) = scale * density(p) from a grid (GridVolume), a constant
// single-scattering albedo, sigma_s = albedo sigma_t, sigma_a = (1 - albedo) sigma_t. The
// majorant is the grid's maximum times the scale on the part of a ray inside the grid's box
// (one global bound: simple, and tight enough for smooth grids; delta and ratio tracking stay
// unbiased with any bound, only slower with a loose one).
#pragma once
#include "scene/media/grid_volume.h"
#include "scene/media/medium.h"

namespace ml {

class GridMedium final : public Medium {
 public:
  // Throws ml::Error for a negative scale or an albedo outside [0, 1].
  GridMedium(GridVolume density, RGB scale, RGB albedo, PhaseFunction phase);
  bool homogeneous() const override { return false; }
  MediumProperties at(const Vec3& p) const override;
  MajorantSegment majorant(const Ray& ray, float tmin, float tmax) const override;
  std::string to_string() const override;
  const GridVolume& density() const { return density_; }

 private:
  GridVolume density_;
  RGB scale_, albedo_, sigma_maj_;
};

}  // namespace ml
