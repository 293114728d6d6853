// The gather side of Multidimensional Lightcuts (Walter et al. 2006; §6.5 of the report): the
// gather tree over one pixel's receiver samples and the bound of a (gather cluster, light
// cluster) pair, apart from the cut (multidimensional_lightcuts.cpp) so that tests can check
// the bound against the true sums it bounds. See multidimensional_lightcuts.h for the method.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "manylight/evaluate/lightcut_bounds.h"
#include "manylight/evaluate/multidimensional_lightcuts.h"

namespace ml {

inline constexpr uint32_t kNoGatherNode = ~0u;  // GatherNode::left and right of a leaf

// What the bounds need of one receiver sample.
struct GatherPoint {
  Vec3 x, n;        // position; shading normal on wo's side
  float a = 0;      // strength maxcomp(w) m
  bool lambertian = false, transmits = false;
  uint32_t max_vpl_depth = 0;
  uint32_t sample = 0;  // index into the pixel's samples
  // f cos <= m (rl cos + rh[k]) toward directions whose half vector with wo is at least the
  // band's angle from the normal (ReceiverBounds' split over m: Lambertian rl = 1, rh = 0;
  // transmitting or unsplit rl = 0, rh = 1). `banded`: rh depends on k, and wo (world) with
  // its cosine to the normal says which k.
  float rl = 0.f;
  std::array<float, kReceiverHalfBands> rh = array_filled<kReceiverHalfBands>(1.f);
  bool banded = false;
  Vec3 wo;
  float cos_o = 1.f;
};

struct GatherNode {
  Vec3 lo, hi, axis;
  float cos_half = 1.f;
  float strength = 0;  // A: sum of a_i
  uint32_t rep = 0;    // index into the GatherPoint array
  uint32_t left = kNoGatherNode, right = kNoGatherNode;
  bool all_lambertian = true, any_transmits = false;
  uint32_t max_vpl_depth = 0;
  // The members' largest GatherPoint::rl and rh[k], and a cone around the wo of the banded
  // ones with their largest cos_o (wo_cos_half > 1: none is banded).
  float rl = 0.f;
  std::array<float, kReceiverHalfBands> rh{};
  Vec3 wo_axis;
  float wo_cos_half = 2.f, cos_o = 0.f;
  bool leaf() const { return left == kNoGatherNode; }
};

// What the bounds need of sample `index` of a pixel (its strength a is 0 when it can receive
// nothing: such samples are left out of the tree).
GatherPoint make_gather_point(const GatherSample& s, uint32_t index, const VPLKernel& kernel);

// A binary tree over the points: nodes[0] is the root (build: see multidimensional_lightcuts.h).
class GatherTree {
 public:
  std::vector<GatherPoint> pts;
  std::vector<GatherNode> nodes;
  void build(uint64_t seed);

 private:
  uint32_t node(uint32_t begin, uint32_t end);
  std::vector<uint32_t> order_;
  float c_ = 0;
  uint64_t seed_ = 0;
};

// Upper bound of sum over gather samples i in G and lights j in C of lum(w_i M(i, j)) with
// visibility 1 (the header's pair bound). The representatives' estimate can exceed it where a
// light node uses the glossy split: the error bound is cluster_error_bound of the two.
// `enclosure`: the scene's closed faces (null: none), which block whole directional clusters.
float pair_bound(const GatherNode& g, const LightTree& tree, uint32_t c, float g_bound, const SceneEnclosure* enclosure);

}  // namespace ml
