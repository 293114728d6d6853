// The instant-radiosity `singularity` parameter (§5 of the report): how the 1/d² singularity
// of the point kernel is handled.
//   clamp (default)  the bounded point kernel G_b = min(G, b) (parameters clamp / clamping)
//   vsl              virtual spherical lights (§5.4, kernel/vsl.h): vsl_radius (0: density
//                    rule), vsl_k (10), vsl_factor (0.25), vsl_samples (4), vsl_max_radius (0.025 x the scene radius). Incompatible with a G
//                    bound. With the lightcuts and stochastic evaluators the radii go into the
//                    VPL records (attach_radii), where the light tree's sphere bounds read them.
//   compensate       the bounded point kernel plus path-traced bias compensation (§5.1,
//                    compensate/path_compensation.h): compensation_depth (4). Needs a finite
//                    bound and a per-receiver evaluator (brute, lightcuts, stochastic) without
//                    reconstruction cuts. Its time is reported as the "compensation" stage.
#pragma once
#include <atomic>
#include <memory>
#include <string>

#include "core/params.h"
#include "manylight/compensate/path_compensation.h"
#include "manylight/kernel/vsl.h"

namespace ml {

class IRSingularity {
 public:
  enum class Mode { Clamp, Vsl, Compensate };
  // `bounded`: the IR has a finite clamp or a clamping; `evaluator`: the evaluator name;
  // `per_receiver`: the IR shades receivers one by one through li() (no whole-image evaluator,
  // no reconstruction cuts).
  IRSingularity(const ParamSet& p, bool bounded, const std::string& evaluator, bool per_receiver);
  Mode mode() const { return mode_; }
  // The kernel for a pass: the point kernel with bound b, or VSLs.
  std::unique_ptr<VPLKernel> make_kernel(float g_bound, float clamp_contribution) const;
  // After kernel.prepare(vpls): copies a VSL kernel's radii into the VPL records, so that an
  // evaluator prepared next (the light tree's sphere bounds) sees them. No-op for point kernels.
  void attach_radii(const VPLKernel& kernel, VPLSet& vpls) const;
  // Called once per render before the first compensate(): b is the IR's bound.
  void prepare(float g_bound, bool direct_as_vpls);
  // Compensation at a receiver (Mode::Compensate only; 0 otherwise), timed for add_stats.
  RGB compensate(const Scene& scene, const Receiver& r, const VPLSet& vpls, const VPLKernel& kernel,
                 const VPLEvaluator& evaluator, Sampler& sampler, LocalCounts& counts, ShadeCounts& shade) const;
  // Times one whole li() call, so the compensation's share of the shading time is known.
  void add_li_seconds(double s) const { li_seconds_.fetch_add(s, std::memory_order_relaxed); }
  // Splits the wall-clock shading seconds of a pass into shading and "compensation" by the
  // compensation's share of the li() thread time (the work runs interleaved in one loop).
  void split_shading_seconds(double shading_wall, RenderStats& stats) const;
  std::string to_string() const;

 private:
  Mode mode_ = Mode::Clamp;
  VSLOptions vsl_;
  int compensation_depth_ = 4;
  std::unique_ptr<PathCompensation> compensation_;
  mutable std::atomic<double> comp_seconds_{0}, li_seconds_{0};
};

}  // namespace ml
