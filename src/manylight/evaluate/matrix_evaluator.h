// Whole-image evaluators (§6.3, §6.4, §6.6): methods that look at the many-light matrix of the
// whole image before shading any receiver — MRCS samples rows of it, LightSlice clusters its
// rows into slices, importance caching evaluates full rows at cache points. They cannot be a
// per-receiver evaluator: they shade at EvalScope::Image, where shade_image() hands the
// valid receivers of the grid, in pixel order, to shade_all().
#pragma once
#include <string>
#include <vector>

#include "manylight/evaluate/evaluator.h"

namespace ml {

// The rows of the matrix for one sample index of a pass: every receiver with the film
// position it was traced through (methods stratify their row or cache choice over the image).
struct ImageReceivers {
  std::vector<Receiver> receivers;
  std::vector<Vec2> pixel;  // film position of receivers[i], in pixels
  int width = 1, height = 1;
  size_t size() const { return receivers.size(); }
};

class MatrixEvaluator : public VPLEvaluator {
 public:
  EvalScope scope() const override { return EvalScope::Image; }
  void shade_image(const Scene& scene, const ImageGrid& grid, const VPLSet& vpls, const VPLKernel& kernel,
                   const ImageSample& sample, std::vector<RGB>& out, ShadeCounts& counts, RenderStats& stats) override;
  // out[i] = the VPL light reflected at receivers[i] toward its wo (no camera-path weight).
  // `seed` drives every random choice, so equal seeds give equal images for any thread count.
  // counts: shadow rays and luminance shares summed over all phases; receivers = rec.size().
  // stats: seconds of each phase, under names starting with the method's name.
  virtual void shade_all(const Scene& scene, const ImageReceivers& rec, const VPLSet& vpls, const VPLKernel& kernel,
                         uint64_t seed, std::vector<RGB>& out, ShadeCounts& counts, RenderStats& stats) const = 0;
};

}  // namespace ml
