// Reconstruction cuts (Walter et al. 2005, §5; §6.2 of the report): Lightcuts over an image
// of receivers that spends shadow rays only where nearby receivers disagree.
//
// The image is covered by blocks of `spacing` pixels; full lightcuts are computed at block
// corners (the samples). A block whose corners differ — a corner without a receiver, another
// mesh or material, shading normals further apart than acos(normal_cos), or camera distances
// that differ by more than depth_ratio — is split in four, down to single pixels, so samples
// gather at geometric discontinuities (Walter's image-space refinement).
//
// Every other pixel runs the Lightcuts cut selection of its own (its own bounds and its own
// running estimate, so the 2% criterion still holds for its material and geometry), but the
// visibility of each cluster C it evaluates comes from the four corner samples of its block
// when they agree: every corner's cut has records overlapping C's subtree (C itself, an
// ancestor, or descendants), and they are all visible or all occluded. Then no shadow ray is
// cast. Visible: C is estimated by its representative's unoccluded value and refined as
// usual, its children taken as visible too without asking again (a part of C that a corner
// culled as unreachable is then visible rather than traced). Occluded: C is discarded whole — it contributes nothing and is neither shaded nor
// refined (Walter's rule; this is what shrinks the cuts where most light is blocked: the
// reconstructed pixels' cuts are a fraction of the samples', bench/RESULTS.md). Where the corners disagree — a shadow boundary crosses the block — or say
// nothing, the shadow ray is cast as in Lightcuts. With spacing 1 every pixel is a sample and
// the result is Lightcuts'.
//
// Like Walter's, this is an interpolation: a shadow smaller than a block that no corner sees
// is missed. The samples' share of the pixels falls with resolution, and so does the cost
// (bench/RESULTS.md, reconstruction cuts).
//
// Several anti-aliasing samples per pixel share one set of samples, as Walter's eye rays of a
// pixel do: shade() keeps its decisions in a ReconstructionPlan, and shade_again() shades the
// next grid of the same VPL set against the plan's corner cuts without computing new ones.
// A receiver there borrows its block's corners when it matches all four of them (the test
// above, receiver against corner); any other gets a full cut of its own.
//
// Parameters (ReconstructionOptions): spacing (8), normal_cos (0.9), depth_ratio (0.1).
#pragma once
#include <cstdint>
#include <vector>

#include "manylight/evaluate/lightcuts.h"
#include "render/image_grid.h"

namespace ml {

// Receivers of one image, one per pixel (row-major); pixels without one are invalid.
// The image's receivers (render/image_grid.h); reconstruction cuts read receivers and valid.
using ReceiverGrid = ImageGrid;

struct ReconstructionOptions {
  int spacing = 8;
  float normal_cos = 0.9f;
  float depth_ratio = 0.1f;
};

// A block of pixels whose four corners (inclusive) agree.
struct ReconstructionBlock {
  int x0, y0, x1, y1;
};

// What shade() decided for one grid (see the file comment).
struct ReconstructionPlan {
  int width = 0, height = 0;
  const VPLSet* vpls = nullptr;  // the set (and its size) the samples' cuts were taken with
  size_t vpl_count = 0;
  std::vector<ReconstructionBlock> blocks;
  // Per pixel: the agreeing block the pixel lies in (for a sample, one it is a corner of), or -1.
  std::vector<int32_t> block_of;
  // Per pixel: its index among the samples, or -1; per sample: its final cut and its surface.
  std::vector<int32_t> slot;
  std::vector<std::vector<CutRecord>> cuts;
  std::vector<SurfaceInteraction> surfaces;
};

struct ReconstructionCounts {
  ShadeCounts samples;        // the corner samples (full lightcuts)
  ShadeCounts reconstructed;  // every other valid pixel
  size_t sample_count = 0, reconstructed_count = 0;
};

class ReconstructionCuts {
 public:
  // Throws ml::Error for spacing < 1, normal_cos outside [-1, 1] or a negative depth_ratio.
  ReconstructionCuts(const LightcutsEvaluator& lightcuts, const ReconstructionOptions& opt);
  // Radiance at every pixel of the grid (black where invalid). The evaluator must have been
  // prepared with `vpls`. is_sample, when given, marks the pixels that were samples.
  // plan, when given, receives what shade_again() needs.
  std::vector<RGB> shade(const Scene& scene, const ReceiverGrid& grid, const VPLSet& vpls, const VPLKernel& kernel,
                         ReconstructionCounts& counts, std::vector<uint8_t>* is_sample = nullptr,
                         ReconstructionPlan* plan = nullptr) const;
  // Another grid of the same size and VPL set shaded against `plan`'s samples (no new samples:
  // pixels that match no block get full cuts, counted as samples). Throws ml::Error when the
  // grid and the plan differ in size.
  std::vector<RGB> shade_again(const Scene& scene, const ReceiverGrid& grid, const ReconstructionPlan& plan,
                               const VPLSet& vpls, const VPLKernel& kernel, ReconstructionCounts& counts) const;
  const ReconstructionOptions& options() const { return opt_; }

 private:
  // Corners a and b (or a receiver and a corner) are alike: same mesh and BSDF, shading normals
  // and camera distances close.
  bool alike(const SurfaceInteraction& a, const SurfaceInteraction& b) const;
  // Shades every pixels[k] (each in plan.block_of's block) with its block's corner cuts as the
  // hint, into out[pixels[k]] and counts[k].
  void shade_blocks(const Scene& scene, const ReceiverGrid& grid, const ReconstructionPlan& plan,
                    const std::vector<size_t>& pixels, const VPLSet& vpls, const VPLKernel& kernel,
                    std::vector<RGB>& out, std::vector<ShadeCounts>& counts) const;
  const LightcutsEvaluator& lc_;
  ReconstructionOptions opt_;
};

}  // namespace ml
