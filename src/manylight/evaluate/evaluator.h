// The evaluate stage (DESIGN.md): which entries of the many-light matrix are computed for a
// receiver. Brute force computes them all (Eq. 8); Lightcuts, MRCS and the others pick fewer.
#pragma once
#include <algorithm>
#include <string>
#include <vector>

#include "accel/accel.h"
#include "manylight/kernel/kernel.h"
#include "render/stats.h"

namespace ml {

struct ShadeCounts {
  uint64_t shadow_rays = 0;
  double bounded_luminance = 0;    // what the image got from visible VPLs
  double unbounded_luminance = 0;  // what it would have got with no bound
  // Cut-based evaluators (Lightcuts, §6.2): clusters in the cuts, summed over receivers, and the
  // largest cut. `receivers` is counted by the caller of shade() (one per call).
  uint64_t cut_size = 0;
  uint64_t max_cut_size = 0;
  // Reconstruction cuts: clusters discarded because every nearby sample saw them occluded.
  uint64_t discarded_clusters = 0;
  uint64_t receivers = 0;
  // Adds o's counters (receivers included; max_cut_size as a maximum).
  void add(const ShadeCounts& o) {
    shadow_rays += o.shadow_rays;
    bounded_luminance += o.bounded_luminance;
    unbounded_luminance += o.unbounded_luminance;
    cut_size += o.cut_size;
    max_cut_size = std::max(max_cut_size, o.max_cut_size);
    discarded_clusters += o.discarded_clusters;
    receivers += o.receivers;
  }
};

// Per-thread scratch memory, reused across receivers so the hot loop never allocates.
struct EvalScratch {
  std::vector<PackedRay> packed;
  std::vector<Ray> rays;
  std::vector<RGB> values;
  std::vector<float> unbounded;
  std::vector<uint8_t> occluded;
};

class VPLEvaluator {
 public:
  virtual ~VPLEvaluator() = default;
  // Called once per VPL set (a pass), before any shade().
  virtual void prepare(const Scene& scene, const VPLSet& vpls) { (void)scene; (void)vpls; }
  virtual RGB shade(const Scene& scene, const Receiver& r, const VPLSet& vpls, const VPLKernel& kernel,
                    EvalScratch& scratch, ShadeCounts& counts) const = 0;
  virtual std::string to_string() const = 0;
  // Method figures of the last prepare() (light-tree build time and size, ...), as
  // RenderStats::values.
  virtual void add_stats(RenderStats& stats) const { (void)stats; }
};

}  // namespace ml
