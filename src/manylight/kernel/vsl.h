// Virtual spherical lights (Hašan, Křivánek, Walter, Bala 2009; §5.4 of the report): each
// surface VPL's flux Φ is spread over the surfaces inside a sphere of radius r around it,
// assumed planar with the VPL's normal (a disk of area π r²). Its light at a receiver x is
//
//   Φ / (π r²) ∫_cone f_x(wo, ω) |cos θ_x| f_y(-ω, wi_y) |cos θ_y| dω
//
// over the cone of directions the sphere subtends at x (cos θ_y = n_y · -ω: the cone of the
// sphere times cos θ_y approximates the solid angle of the tilted disk). Far from the VPL the
// cone is π r² / d² and this tends to the point kernel Φ f_x f_y cos cos / d²; near it the
// integral stays finite (at most 2 Φ f_x f_y / r²), so no bound is needed. Visibility is the
// single shadow ray to the centre, as in the paper. When x is inside the sphere the cone is
// clamped to the hemisphere above x (the paper's rule).
//
// The integral is estimated with `samples` directions uniform in the cone (stratified in the
// polar angle), from a generator seeded by the receiver and VPL positions: deterministic per
// matrix entry, so an evaluator that asks twice gets the same value.
//
// Radius: `radius` > 0 gives every VPL that radius; otherwise the radius of VPL j is
// `k_factor` times the distance to its k-th nearest surface VPL (the paper's density rule),
// at most `max_radius` times the scene's bounding radius,
// computed in prepare() with a kd-tree over all surface VPLs (a VPL whose k-th neighbour
// coincides with it gets radius 0: the point kernel). Radii given by set_radii(), where > 0,
// win.
// Only Surface VPLs become spheres: Oriented (on an emitter), Directional and LightRef VPLs
// go through the unbounded point kernel.
#pragma once
#include <vector>

#include "manylight/kernel/point_vpl.h"
#include "manylight/stages.h"

namespace ml {

struct VSLOptions {
  float radius = 0.f;     // absolute radius; 0: from the VPL density
  int k = 10;             // density rule: k-th nearest neighbour ...
  // ... distance times this. 0.25, not 1: spheres as large as the 10th-neighbour distance
  // overlap the scene's geometry where VPLs are sparse (the sphere cone over-counts light
  // near d ~ r; measured in bench/RESULTS.md, "Figures from source comments").
  float k_factor = 0.25f;
  int samples = 4;        // cone directions per matrix entry
  // Cap on density-rule radii, a fraction of the scene's bounding radius (0: none). Sparse
  // VPL sets give spheres wider than the scene's features, and the sphere's cone then
  // over-counts (bench/RESULTS.md, "Figures from source comments").
  float max_radius = 0.025f;
};

class VSLKernel final : public VPLKernel {
 public:
  explicit VSLKernel(const VSLOptions& o);
  KernelEval eval(const Scene& scene, const Receiver& r, const VPL& vpl) const override;
  void prepare(const Scene& scene, const VPLSet& vpls) override;
  KernelEval eval_index(const Scene& scene, const Receiver& r, const VPLSet& vpls, size_t j) const override;
  std::string to_string() const override;
  // The sphere kernel of one VPL with a given radius (radius <= 0: the point kernel).
  KernelEval eval_radius(const Scene& scene, const Receiver& r, const VPL& vpl, float radius) const;
  // Radii of the VPLs of the last prepare() (0 for VPLs that are not spheres).
  const std::vector<float>& radii() const { return radii_; }
  // Per-VPL radii for the next prepare() (index j: VPL j; <= 0 or past the end: the rule).
  void set_radii(std::vector<float> radii) { own_radii_ = std::move(radii); }
  KernelBounds bounds() const override { return KernelBounds{kInfinity, true, radii_}; }
  double bytes_per_vpl() const override { return point_.bytes_per_vpl() + double(sizeof(Prepared) + 2 * sizeof(float)); }

 private:
  // Per-VPL data decoded once per set (as PointVPLKernel does): frame, incident direction
  // and, for Lambertian VPLs, flux * f_y and the side they reflect to.
  struct Prepared {
    Frame frame;
    Vec3 inc_local;
    RGB flux_f;
    float incident_side = 1.f;
    bool lambertian = false;
    bool smooth = false;  // VPL::smooth(): light leaves only above both normals
    Vec3 ng;              // the VPL's geometric normal
  };
  static Prepared prepare_one(const Scene& scene, const VPL& vpl);
  KernelEval eval_sphere(const Scene& scene, const Receiver& r, const VPL& vpl, float radius, const Prepared& c) const;
  VSLOptions o_;
  PointVPLKernel point_;
  const VPLSet* prepared_set_ = nullptr;
  std::vector<float> radii_, own_radii_;
  std::vector<Prepared> prepared_;
};

// Distance from each point to its k-th nearest other point (kd-tree; k >= 1). With fewer than
// k + 1 points, the distance to the farthest one (0 for a single point).
std::vector<float> kth_nearest_distances(const std::vector<Vec3>& points, int k);

// The kernel row `vsl`: parameters vsl_radius, vsl_k, vsl_factor, vsl_samples, vsl_max_radius.
std::unique_ptr<VPLKernel> create_vsl_kernel(const ParamSet& params);
std::vector<StageParam> vsl_kernel_params();

}  // namespace ml
