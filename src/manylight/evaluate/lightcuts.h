// Lightcuts (Walter et al. 2005; §6.2 of the report): a cut through the light tree chosen per
// receiver by analytic error bounds.
//
// Per receiver: the cut starts as the roots of the three trees (light_tree.h). A cluster C is
// estimated by its representative j: value_j (the kernel's value, with j's shadow ray) times
// w_C / w_j, which is unbiased over the random choice of j (P(j) = w_j / w_C). Its error is at
// most its bound lum(I_C) M G (lightcut_bounds.h; visibility bound 1): both the estimate and the
// true sum lie in [0, bound]. The cluster with the largest bound is replaced by its children
// (a priority queue) until every bound is at most `threshold` times the luminance of the
// current total estimate (Walter's 2% Weber-law criterion), or the cut holds `max_cut`
// clusters. One child shares the parent's representative and reuses its evaluated value, so a
// refinement costs at most one shadow ray (Walter §4). Singletons are exact. Clusters whose
// bound is 0 (behind the receiver, black, deeper than the receiver's max_vpl_depth) are culled:
// their contribution is provably zero, they cost nothing and are not counted in the cut size.
//
// With threshold -> 0 and max_cut >= the number of lights, every cluster that can contribute
// is refined down to its lights and Lightcuts equals brute force (Eq. 8) up to rounding.
//
// Parameters: threshold (0.02), max_cut (1000), seed (0; mixed with a hash of the VPL set, it
// picks the representatives when the tree is built).
#pragma once
#include <vector>

#include "manylight/evaluate/evaluator.h"
#include "manylight/evaluate/light_tree.h"

namespace ml {

// One cluster of a receiver's final cut, with what its representative's shadow ray found
// (reconstruction cuts borrow it for nearby receivers).
struct CutRecord {
  uint32_t node;
  int8_t visibility;  // 1 visible, 0 occluded, -1 no ray (the representative sends nothing here)
  // Not in the cut: a cluster or light the scene's closed box stops (enclosure.h), culled and
  // recorded as occluded for reconstruction cuts.
  bool culled = false;
};

struct CutResult {
  // The sum of the final cut's cluster bounds: a guaranteed bound on the luminance error
  // against brute force (each cluster's estimate and true value both lie in [0, bound],
  // visibility included; singletons are exact).
  double error_bound = 0;
  std::vector<CutRecord> cut;  // sorted by node index
};

// For reconstruction cuts: what nearby samples saw of node C's subtree. 1: visible (C's
// representative is taken as visible, no shadow ray); 0: occluded (C is discarded from the
// cut, not refined; counted in ShadeCounts::discarded_clusters); -1: a shadow ray decides.
class VisibilityHint {
 public:
  virtual ~VisibilityHint() = default;
  virtual int visibility(uint32_t node) const = 0;
};

struct LightcutsOptions {
  float threshold = 0.02f;
  int max_cut = 1000;
  uint64_t seed = 0;
};

// A deterministic 64-bit digest of a VPL set (per-set seeds: the set depends on the render
// seed and pass, so evaluators need no seed of their own to decorrelate passes).
uint64_t hash_vpl_set(const VPLSet& vpls);

class LightcutsEvaluator final : public VPLEvaluator {
 public:
  // Throws ml::Error for a threshold outside [0, 1) or max_cut < 1.
  explicit LightcutsEvaluator(const LightcutsOptions& opt);
  void prepare(const Scene& scene, const VPLSet& vpls) override;
  RGB shade(const Scene& scene, const Receiver& r, const VPLSet& vpls, const VPLKernel& kernel, EvalScratch& scratch,
            ShadeCounts& counts) const override;
  // shade() with its final cut in `result` (when given), and shadow rays replaced by `hint`
  // wherever it knows the answer (when given).
  RGB shade_cut(const Scene& scene, const Receiver& r, const VPLSet& vpls, const VPLKernel& kernel,
                ShadeCounts& counts, CutResult* result, const VisibilityHint* hint) const;
  std::string to_string() const override;
  void add_stats(RenderStats& stats) const override;
  const LightTree& tree() const { return tree_; }

 private:
  LightcutsOptions opt_;
  LightTree tree_;
};

}  // namespace ml
