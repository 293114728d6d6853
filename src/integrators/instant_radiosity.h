// Instant radiosity (Keller 1997; §2-§5 of the report): per pass, a fresh VPL set by random
// walks (§4.1), then every receiver lit by the VPLs through a kernel and an evaluator.
// Passes are independent and averaged; with no bound the estimate is unbiased (§4) and
// converges to the path tracer's image.
//
// Parameters:
//   vpls (1000)           VPLs per pass (whole light paths are kept: a pass may hold a few more)
//   passes (1)            independent VPL sets; total samples per pixel = passes * spp per pass
//   clamp (none)          bound b of G_b = min(G, b) (§5); "none" disables bounding
//   clamping (unset)      Mitsuba's relative clamping: b = 1 / (clamping * scene radius)^2
//   clamp_contribution (none)  cap on the luminance of one VPL's contribution at a receiver
//   direct (nee)          "nee": direct light by next-event estimation, VPLs for indirect only;
//                         "vpl": direct light as VPLs too (area lights -> oriented VPLs,
//                         environment -> directional VPLs, delta lights exact)
//   max_depth (-1)        Mitsuba's path-length convention, as the path tracer
//   rr_depth (1)          light-path vertex from which Russian roulette applies
//   specular_depth (8)    delta bounces followed from the camera before shading
//   evaluator (brute)     which matrix entries are computed (§6): "brute" (Eq. 8, every VPL),
//                         "lightcuts" (§6.2; parameters threshold (0.02), max_cut (1000),
//                         reconstruction (0): > 0 turns on Walter's reconstruction cuts with
//                         samples every that many pixels, reconstruction_cuts.h),
//                         "stochastic" (Stochastic Lightcuts; parameter cut_size (32)),
//                         whole-image evaluators (matrix_evaluator.h): "mrcs" (§6.3; rows
//                         (300), clusters (1000)), "lightslice" (§6.4; slices (256), clusters
//                         (300), refined (2 * clusters), neighbors (8)), "importance-caching"
//                         (§6.6; caches (256), samples (64), cache_neighbors (4))
//   singularity           besides ir_singularity.h's values: "screen-space" (§5.2; ss_iterations
//                         (2)) and "local" (§5.3; local_tile (8), local_vpls (64)), whole-image
//                         compensation of the bound (ir_local_compensation.h)
// The methods `lightcuts` and `stochastic-lightcuts` are this integrator with the evaluator
// preset and direct light as VPLs by default (Lightcuts treats direct lights as lights);
// `mrcs` and `lightslice` likewise (direct light as VPLs, as in the papers), and
// `importance-caching` with direct light by NEE.
#pragma once
#include <atomic>
#include <memory>

#include "core/rng.h"
#include "manylight/evaluate/evaluator.h"
#include "integrators/ir_singularity.h"
#include "integrators/ir_local_compensation.h"
#include "manylight/evaluate/matrix_evaluator.h"
#include "manylight/generate/random_walk.h"
#include "manylight/kernel/kernel.h"
#include "render/integrator.h"

namespace ml {

// A method row built on this integrator: its name and the defaults it changes.
struct IRMethod {
  const char* name = "ir";
  const char* evaluator = "brute";
  const char* direct = "nee";
};

class InstantRadiosity final : public Integrator {
 public:
  explicit InstantRadiosity(const ParamSet& params, const IRMethod& method = IRMethod{});
  std::string name() const override { return name_; }
  int total_spp(int requested, bool explicit_request) override;
  int pass_spp(int pass, int spp_left) const override;
  void render_pass(const Scene& scene, const RenderOptions& opt, int pass, int first_sample, int spp, Film& film,
                   RenderStats& stats, const ProgressFn& progress) override;
  std::string to_string() const override;

  // Generates the VPL set of pass `pass` (exposed for tests and benchmarks).
  VPLSet generate(const Scene& scene, uint64_t seed, int pass, uint64_t& rays) const;
  // The camera path of one sample up to its receiver (a row of the many-light matrix):
  // emission met on the way, and direct light by NEE when direct=nee, go into L, the path
  // throughput into beta. False when the path ends before a surface that can be shaded.
  bool trace_receiver(const Scene& scene, const Ray& camera_ray, Sampler& sampler, LocalCounts& counts, Receiver& r,
                      RGB& L, RGB& beta) const;
  // Radiance of one camera sample with a given VPL set.
  RGB li(const Scene& scene, const Ray& ray, const VPLSet& vpls, Sampler& sampler, LocalCounts& counts,
         ShadeCounts& shade) const;
  float g_bound(const Scene& scene) const;

 private:
  // Per-receiver evaluators: each pixel sample shaded through li().
  void render_pass_pixels(const Scene& scene, const RenderOptions& opt, const VPLSet& set, int first_sample, int spp,
                          Film& film, RenderStats& stats, const ProgressFn& progress);
  // Reconstruction cuts: every sample index of the pass shades the whole image's receivers
  // together (instant_radiosity_rc.cpp).
  void render_pass_reconstruction(const Scene& scene, const RenderOptions& opt, const VPLSet& set, int first_sample,
                                  int spp, Film& film, RenderStats& stats, const ProgressFn& progress);
  // Whole-image evaluators (MRCS, LightSlice, importance caching): per sample index, every
  // pixel's receiver first, then one shade_all() (instant_radiosity_matrix.cpp).
  void render_pass_matrix(const Scene& scene, const RenderOptions& opt, int pass, const VPLSet& set, int first_sample,
                          int spp, Film& film, RenderStats& stats, const ProgressFn& progress);

  // singularity=screen-space|local: the bounded pass of the whole image, then its compensation
  // (instant_radiosity_local.cpp).
  void render_pass_local_compensation(const Scene& scene, const RenderOptions& opt, int pass, const VPLSet& set,
                                      int first_sample, int spp, Film& film, RenderStats& stats,
                                      const ProgressFn& progress);

  std::string name_;
  size_t vpls_;
  int passes_, max_depth_, rr_depth_, specular_depth_;
  float clamp_, clamping_, clamp_contribution_;
  bool direct_as_vpls_;
  int spp_per_pass_ = 1;
  std::unique_ptr<VPLEvaluator> evaluator_;         // null when matrix_evaluator_ is set
  std::unique_ptr<MatrixEvaluator> matrix_evaluator_;
  mutable std::unique_ptr<VPLKernel> kernel_;
  std::unique_ptr<IRSingularity> singularity_;  // parameter `singularity` (ir_singularity.h)
  LocalCompensation local_comp_;  // singularity=screen-space|local (ir_local_compensation.h)
  // The evaluator's figures over all passes so far (shadow_rays: the evaluator's own).
  ShadeCounts pass_sum_;
  uint64_t pixel_passes_ = 0;  // film pixels times passes rendered (shadow_rays_per_pixel)
  int reconstruction_ = 0;  // spacing of the reconstruction-cut samples; 0: off
  uint64_t rc_samples_ = 0, rc_pixels_ = 0;
};

std::unique_ptr<Integrator> create_instant_radiosity(const ParamSet& params);
std::unique_ptr<Integrator> create_lightcuts(const ParamSet& params);
std::unique_ptr<Integrator> create_stochastic_lightcuts(const ParamSet& params);
std::unique_ptr<Integrator> create_mrcs(const ParamSet& params);
std::unique_ptr<Integrator> create_lightslice(const ParamSet& params);
std::unique_ptr<Integrator> create_importance_caching(const ParamSet& params);

}  // namespace ml
