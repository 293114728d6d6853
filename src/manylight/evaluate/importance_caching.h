// Importance caching (Georgiev, Křivánek, Popov, Slusallek 2012; §6.6 of the report).
//   1. cache points: `caches` receivers stratified over the image (one per grid cell, as MRCS
//      picks rows); at each, every VPL is evaluated with a shadow ray, giving two
//      distributions over the VPLs: F (full contribution, luminance, visibility included)
//      and U (unoccluded contribution: the same without visibility);
//   2. a receiver takes its `cache_neighbors` nearest caches (distance: squared position
//      difference over the squared scene radius plus 1 - cos between the normals) and draws
//      `samples` VPLs by one-sample multiple importance sampling over three strategies chosen
//      with equal probability: F of a random nearby cache, U of a random nearby cache, and
//      the conservative uniform distribution (which covers VPLs the caches do not see:
//      Georgiev et al.'s conservative distribution guards against exactly that);
//   3. each sample is weighted by the balance heuristic, i.e. divided by the average of the
//      three strategies' probabilities (each itself the average over the nearby caches), and
//      traced with its shadow ray.
// Every VPL has probability >= 1 / (3n), so the estimate is unbiased for any cache set.
// Stats: seconds "importance_caching_caches", "importance_caching_render"; values
// "importance_caching_caches".
#pragma once
#include <memory>
#include "manylight/evaluate/matrix_evaluator.h"
#include "manylight/stages.h"

namespace ml {

struct ImportanceCachingOptions {
  int caches = 256;         // cache points (fewer when grid cells are empty)
  int samples = 64;         // VPLs sampled per receiver
  int cache_neighbors = 4;  // nearest caches whose distributions a receiver uses
};

class ImportanceCachingEvaluator final : public MatrixEvaluator {
 public:
  explicit ImportanceCachingEvaluator(const ImportanceCachingOptions& o);
  void shade_all(const Scene& scene, const ImageReceivers& rec, const VPLSet& vpls, const VPLKernel& kernel,
                 uint64_t seed, std::vector<RGB>& out, ShadeCounts& counts, RenderStats& stats) const override;
  std::string to_string() const override;
  // Per cache, two CDFs over the VPLs and the full rows while they are built.
  double bytes_per_vpl() const override { return (2.0 + 2.0) * sizeof(float) * o_.caches + 64.0; }

 private:
  ImportanceCachingOptions o_;
};

// The evaluator row `importance-caching`: caches, samples, cache_neighbors.
std::unique_ptr<VPLEvaluator> create_importance_caching_evaluator(const ParamSet& params);
std::vector<StageParam> importance_caching_params();

}  // namespace ml
