// Multidimensional Lightcuts (Walter, Arbree, Bala, Greenberg 2006; §6.5 of the report): the
// radiance of a whole pixel — the sum over its receiver samples i (anti-aliasing, lens, ...;
// weight w_i) and lights j of w_i M(i, j) — is estimated by a cut through the product graph
// of a gather tree over the pixel's receivers and the light tree over the VPLs (light_tree.h).
//
// Gather tree (per pixel): a binary tree over the receivers, split top-down at the median of
// the largest axis of the 6D key (position, c x shading normal with c the diagonal of the
// positions' box, Walter's light-tree scaling used for the gather side too). A node keeps the
// box of its positions, a cone around the normals (on the side of wo), the sum A of the
// members' strengths a_i = maxcomp(w_i) m_i (m_i: the receiver's material bound, as
// lightcut_bounds.h's ReceiverBounds::m), and a representative picked like the light tree's:
// P(rep = i) = a_i / A. Receivers with a_i = 0 cannot receive light and are left out.
//
// Pair (G, C): estimated by the representatives' entry with one shadow ray,
//     w_g M(g, c) (A_G / a_g) (W_C / w_c),
// unbiased over the choice of representatives. Its bound (visibility 1) generalises the
// Lightcuts bound to a box of receivers: lum(I_C) A_G x cos x G, where the material cosine is
// taken between the gather cone and the box of directions from the gather box to the light box
// (their Minkowski difference), G uses the light cone against the same directions and the
// distance between the two boxes, and for oriented clusters seen by Lambertian receivers it is
// also <= lum(I_C) A_G b (the kernel's bound on G). Glossy receivers (gather_tree.h) keep the
// split of lightcut_bounds.h over their strength, f cos <= m (rl cos + rh[k]) for half vectors
// at least band k's angle from the normal; a gather node keeps its members' largest rl and
// rh[k] and a cone of their wo, and the pair's material factor is then at most
// rl max cos + rh[k] for the band its wo cone and directions allow. Both the estimate and the
// true sum lie in [0, bound] (a_g bounds the representative's share, and each member's
// ratios are at most the node's), so the bound is the pair's error bound.
//
// Cut: starts at (gather root, light root) for each light kind; the pair with the largest
// bound is refined until every bound is <= threshold x the current pixel estimate, or the cut
// holds max_cut pairs. Refinement splits one side, as Walter et al. 2006 §4.2: the side whose
// bounding extent is larger relative to the pair's distance (gather: box diagonal / distance;
// light: box diagonal / distance, or for directional clusters the diagonal of their box of
// directions); a leaf side is never split. The child that keeps the parent's representatives
// reuses its value (at most one new shadow ray per refinement). Leaf x leaf pairs are exact,
// pairs with bound 0 are culled. With threshold -> 0 and max_cut >= receivers x lights the
// result equals per-sample brute force (Eq. 8) averaged over the pixel's samples.
//
// Parameters (MDLCOptions; the evaluator row `mdlc`): threshold (0.02), max_cut (0:
// kPairsPerSample = 1000 pairs per receiver sample of the pixel, Lightcuts' per-receiver cap,
// so that MDLC never has a smaller budget than spp separate lightcuts: a fixed cap leaves
// glossy pixels at the cap), spp (0: --spp, else 8 receiver samples per pixel and pass).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "manylight/evaluate/evaluator.h"
#include "manylight/evaluate/light_tree.h"
#include "manylight/stages.h"

namespace ml {

struct MDLCOptions {
  static constexpr int kPairsPerSample = 1000;
  static constexpr int kDefaultSpp = 8;
  float threshold = 0.02f;
  int max_cut = 0;  // 0: kPairsPerSample times the pixel's receiver samples
  int spp = 0;      // receiver samples per pixel and pass; 0: --spp when given, else kDefaultSpp
  uint64_t seed = 0;
};

struct MDLCCounts {
  uint64_t shadow_rays = 0;
  uint64_t pairs = 0;          // node pairs in the final cut (culled pairs not counted)
  uint64_t gather_nodes = 0;   // nodes of the gather tree
  double error_bound = 0;      // sum of the final cut's pair bounds (luminance)
  // Luminance of the final cut's exact (leaf x leaf) pairs without visibility: with
  // error_bound, a bound on the pixel's sum over every sample and VPL with visibility 1.
  double exact_unshadowed = 0;
};

class MultidimensionalLightcuts final : public VPLEvaluator {
 public:
  // Throws ml::Error for a threshold outside [0, 1), max_cut < 0 or spp outside [0, 4096].
  explicit MultidimensionalLightcuts(const MDLCOptions& opt);
  EvalScope scope() const override { return EvalScope::PixelGroup; }
  // Builds the light tree over a VPL set (once per set, before shade_pixel). The gather x
  // light pair bounds are for point lights: no sphere radii.
  void prepare(const Scene& scene, const VPLSet& vpls, const KernelBounds& bounds = {}) override;
  bool supports_spheres() const override { return false; }
  int spp_per_pass(int requested, bool explicit_request) const override;
  RGB shade_group(const Scene& scene, const std::vector<GatherSample>& samples, const VPLSet& vpls,
                  const VPLKernel& kernel, ShadeCounts& counts) const override;
  void add_stats(RenderStats& stats) const override;
  // The sum over samples i and VPLs j of weight_i M(i, j) V(i, j), estimated by the cut.
  RGB shade_pixel(const Scene& scene, const std::vector<GatherSample>& samples, const VPLSet& vpls,
                  const VPLKernel& kernel, MDLCCounts& counts) const;
  const LightTree& tree() const { return tree_; }
  const MDLCOptions& options() const { return opt_; }
  std::string to_string() const override;
  double bytes_per_vpl() const override { return kLightTreeBytesPerLight; }

 private:
  MDLCOptions opt_;
  LightTree tree_;
};

// The evaluator row `mdlc`: threshold, max_cut (node pairs per pixel), spp.
std::unique_ptr<VPLEvaluator> create_mdlc_evaluator(const ParamSet& params);
std::vector<StageParam> mdlc_params();

}  // namespace ml
