// LightSlice (Ou and Pellacini 2011; §6.4 of the report): MRCS's global clustering refined
// per slice of receivers.
//   1. slices: the receivers are split into `slices` groups by position and normal (a 6D
//      kd-split: the most populous slice is cut at the median of its widest dimension, with
//      positions in units of the scene's bounding radius and unit normals as they are);
//   2. one random receiver per slice is its representative; their rows form the reduced
//      matrix R (visibility included) and MRCS's two-phase algorithm clusters its columns
//      into `clusters` global clusters;
//   3. per slice, R is restricted to the rows of the slice and its `neighbors` - 1 nearest
//      slices (6D centroid distance) and the global clusters are refined on that local
//      matrix by splitting the locally costliest until `refined` clusters;
//   4. each slice's receivers are shaded by representatives of its own clusters (drawn by
//      local column norm, weighted by cluster norm sum / representative norm).
// With one slice and refined = clusters it is MRCS with one row, random numbers included
// (matrix_rng); with clusters = n it is Eq. 8. Stats: seconds "lightslice_reduced_matrix", "lightslice_clustering",
// "lightslice_render"; values "lightslice_slices", "lightslice_avg_clusters".
#pragma once
#include <memory>
#include "manylight/evaluate/matrix_evaluator.h"
#include "manylight/stages.h"

namespace ml {

struct LightSliceOptions {
  int slices = 256;
  int clusters = 300;   // global clusters
  int refined = 0;      // clusters per slice after local refinement (>= clusters); 0: 2 * clusters
  int neighbors = 8;    // slices whose rows refine a slice's clusters, itself included
};

class LightSliceEvaluator final : public MatrixEvaluator {
 public:
  explicit LightSliceEvaluator(const LightSliceOptions& o);
  void shade_all(const Scene& scene, const ImageReceivers& rec, const VPLSet& vpls, const VPLKernel& kernel,
                 uint64_t seed, std::vector<RGB>& out, ShadeCounts& counts, RenderStats& stats) const override;
  std::string to_string() const override;
  // The reduced matrix: one row per slice.
  double bytes_per_vpl() const override { return 3.0 * sizeof(float) * o_.slices + 64.0; }

 private:
  LightSliceOptions o_;
};

// The evaluator row `lightslice`: slices, clusters, refined, neighbors.
std::unique_ptr<VPLEvaluator> create_lightslice_evaluator(const ParamSet& params);
std::vector<StageParam> lightslice_params();

}  // namespace ml
