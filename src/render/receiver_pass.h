// The one receiver pass of the many-light methods (DESIGN.md): camera samples are traced to
// receivers (rows of the many-light matrix) once, then handed to the evaluator per receiver,
// per pixel group (MDLC) or as the whole image (reconstruction cuts, matrix methods), with
// the compensation per receiver (path-traced) or over the image (screen-space, local VPLs).
// Statistics and per-stage timing ("shading", "compensation") are collected here, and the
// film is fed here, for every combination of stages.
//
// The random numbers of sample k of pixel p depend only on (seed, p, k) (pixel_loop.h), and
// whole-image work only on (seed, pass, k): images are identical for any thread count.
#pragma once
#include <vector>

#include "core/sampler.h"
#include "render/image_grid.h"
#include "render/integrator.h"
#include "render/receiver.h"
#include "render/shade_counts.h"

namespace ml {

enum class CompensationAt { None, Receiver, Image };

// What the pass needs of a many-light integrator: its stages as seen from the receivers.
class ReceiverShading {
 public:
  virtual ~ReceiverShading() = default;
  virtual EvalScope eval_scope() const = 0;
  virtual CompensationAt compensation_at() const = 0;
  // The camera path of one sample up to its receiver: emission met on the way (and direct
  // light by NEE, when the pipeline does so) into L, the path throughput into beta. False
  // when the path ends before a surface that can be shaded.
  virtual bool trace(const Scene& scene, const Ray& camera_ray, Sampler& sampler, LocalCounts& counts, Receiver& r,
                     RGB& L, RGB& beta) const = 0;
  // EvalScope::Receiver.
  virtual RGB shade(const Scene& scene, const Receiver& r, ShadeCounts& counts) const;
  // EvalScope::PixelGroup.
  virtual RGB shade_group(const Scene& scene, const std::vector<GatherSample>& samples, ShadeCounts& counts) const;
  // EvalScope::Image.
  virtual void shade_image(const Scene& scene, const ImageGrid& grid, const ImageSample& sample, std::vector<RGB>& out,
                           ShadeCounts& counts, RenderStats& stats);
  // CompensationAt::Receiver.
  virtual RGB compensate(const Scene& scene, const Receiver& r, Sampler& sampler, LocalCounts& counts,
                         ShadeCounts& shade) const;
  // CompensationAt::Image.
  virtual void compensate_image(const Scene& scene, const ImageGrid& grid, const std::vector<RGB>& vpl_light,
                                const ImageSample& sample, std::vector<RGB>& out, RenderStats& stats);
};

// Renders samples [first_sample, first_sample + spp) of every pixel of pass `pass` into the
// film; returns what shading cost and found (receivers, shadow rays, cuts, bounding).
ShadeCounts run_receiver_pass(const Scene& scene, const RenderOptions& opt, int pass, int first_sample, int spp,
                              Film& film, RenderStats& stats, const ProgressFn& progress, ReceiverShading& shading);

// The figures of shading over every pass so far (`total`, over `pixel_passes` = film pixels x
// passes): shadow rays per receiver and per pixel, cut sizes, the share bounding removed, and
// for pixel groups the node pairs and gather nodes per pixel.
void publish_shade_figures(const ShadeCounts& total, uint64_t pixel_passes, EvalScope scope, RenderStats& stats);

}  // namespace ml
