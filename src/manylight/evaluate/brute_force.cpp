#include "manylight/evaluate/brute_force.h"
#include <fmt/format.h>
#include "core/error.h"

namespace ml {

RGB BruteForceEvaluator::shade(const Scene& scene, const Receiver& r, const VPLSet& set, const VPLKernel& kernel,
                               EvalScratch& scratch, ShadeCounts& counts) const {
  constexpr size_t kBatch = 256;
  RGB sum;
  const size_t n = set.vpls.size();
  scratch.packed.resize(kBatch);
  scratch.values.resize(kBatch);
  scratch.unbounded.resize(kBatch);
  for (size_t start = 0; start < n; start += kBatch) {
    size_t end = std::min(n, start + kBatch);
    // Rays are written straight into Embree's layout; only non-zero entries get one.
    size_t m = kernel.eval_batch(scene, r, set, start, end, scratch.packed.data(), scratch.values.data(),
                                 scratch.unbounded.data());
    if (m == 0) continue;
    scene.accel().occluded_packed(std::span<PackedRay>(scratch.packed.data(), m));
    counts.shadow_rays += m;
    for (size_t k = 0; k < m; ++k) {
      if (scratch.packed[k].occluded()) continue;
      sum += scratch.values[k];
      counts.bounded_luminance += scratch.values[k].luminance();
      counts.unbounded_luminance += scratch.unbounded[k];
    }
  }
  return sum;
}

std::vector<StageParam> brute_force_params() { return {}; }

std::unique_ptr<VPLEvaluator> create_brute_force_evaluator(const ParamSet&) {
  return std::make_unique<BruteForceEvaluator>();
}

}  // namespace ml
