#include "manylight/evaluate/multidimensional_lightcuts.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>

#include "core/error.h"
#include "core/rng.h"
#include "manylight/evaluate/lightcut_bounds.h"
#include "manylight/evaluate/lightcuts.h"

namespace ml {

namespace {

constexpr uint32_t kNoNode = ~0u;

// What the bounds need of one receiver sample.
struct GatherPoint {
  Vec3 x, n;        // position; shading normal on wo's side
  float a = 0;      // strength maxcomp(w) m
  bool lambertian = false, transmits = false;
  uint32_t max_vpl_depth = 0;
  uint32_t sample = 0;  // index into the pixel's samples
};

struct GatherNode {
  Vec3 lo, hi, axis;
  float cos_half = 1.f;
  float strength = 0;  // A: sum of a_i
  uint32_t rep = 0;    // index into the GatherPoint array
  uint32_t left = kNoNode, right = kNoNode;
  bool all_lambertian = true, any_transmits = false;
  uint32_t max_vpl_depth = 0;
  bool leaf() const { return left == kNoNode; }
};

class GatherTree {
 public:
  std::vector<GatherPoint> pts;
  std::vector<GatherNode> nodes;

  void build(uint64_t seed) {
    nodes.clear();
    order_.resize(pts.size());
    for (uint32_t i = 0; i < pts.size(); ++i) order_[i] = i;
    AABB box;
    for (const GatherPoint& p : pts) box.expand(p.x);
    c_ = length(box.hi - box.lo);
    seed_ = seed;
    node(0, uint32_t(pts.size()));
  }

 private:
  std::vector<uint32_t> order_;
  float c_ = 0;
  uint64_t seed_ = 0;

  uint32_t node(uint32_t begin, uint32_t end) {
    const uint32_t id = uint32_t(nodes.size());
    nodes.emplace_back();
    if (end - begin == 1) {
      const GatherPoint& p = pts[order_[begin]];
      GatherNode& g = nodes[id];
      g.lo = g.hi = p.x;
      g.axis = p.n;
      g.cos_half = 1.f;
      g.strength = p.a;
      g.rep = order_[begin];
      g.all_lambertian = p.lambertian;
      g.any_transmits = p.transmits;
      g.max_vpl_depth = p.max_vpl_depth;
      return id;
    }
    // Split at the median of the largest axis of the 6D key (position, c normal).
    float ext[6];
    for (int k = 0; k < 6; ++k) {
      float lo = kInfinity, hi = -kInfinity;
      for (uint32_t i = begin; i < end; ++i) {
        const GatherPoint& p = pts[order_[i]];
        float v = k < 3 ? p.x[k] : c_ * p.n[k - 3];
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      ext[k] = hi - lo;
    }
    const int axis = int(std::max_element(ext, ext + 6) - ext);
    const uint32_t mid = begin + (end - begin) / 2;
    auto coord = [&](uint32_t i) { return axis < 3 ? pts[i].x[axis] : pts[i].n[axis - 3]; };
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                     [&](uint32_t a, uint32_t b) { return coord(a) < coord(b) || (coord(a) == coord(b) && a < b); });
    const uint32_t l = node(begin, mid), r = node(mid, end);
    GatherNode& g = nodes[id];
    const GatherNode &gl = nodes[l], &gr = nodes[r];
    g.left = l;
    g.right = r;
    g.lo = vmin(gl.lo, gr.lo);
    g.hi = vmax(gl.hi, gr.hi);
    g.strength = gl.strength + gr.strength;
    g.all_lambertian = gl.all_lambertian && gr.all_lambertian;
    g.any_transmits = gl.any_transmits || gr.any_transmits;
    g.max_vpl_depth = std::max(gl.max_vpl_depth, gr.max_vpl_depth);
    // Representative: the left or right one with probability proportional to strength, so
    // that P(rep = i) = a_i / A (by induction), from a hash: deterministic.
    uint64_t h = hash_combine(seed_, id);
    float u = float(h >> 40) * 0x1p-24f;
    g.rep = u * g.strength < gl.strength ? gl.rep : gr.rep;
    // Normal cone: around the mean normal, as wide as the farthest member (exact for the
    // members; a few ulps of slack).
    Vec3 sum(0.f);
    for (uint32_t i = begin; i < end; ++i) sum += pts[order_[i]].n;
    float len = length(sum);
    if (len < 1e-3f) {
      g.axis = Vec3(0, 0, 1);
      g.cos_half = -1.f;
    } else {
      g.axis = sum / len;
      float ch = 1.f;
      for (uint32_t i = begin; i < end; ++i) ch = std::min(ch, dot(g.axis, pts[order_[i]].n));
      g.cos_half = std::max(-1.f, ch - kCosSlack);
    }
    return id;
  }
};

// Upper bound of sum over gather samples i in G and lights j in C of lum(w_i M(i, j)) with
// visibility 1 (the header's pair bound).
// `enclosure`: the scene's closed faces (null: none), which block whole directional clusters.
float pair_bound(const GatherNode& g, const LightTree& tree, uint32_t c, float g_bound, const SceneEnclosure* enclosure) {
  if (!(tree.weight(c) > 0.f) || !(g.strength > 0.f) || tree.min_depth(c) > g.max_vpl_depth) return 0.f;
  const LightTreeKind kind = tree.kind(c);
  // Directions from the receivers toward the lights.
  Vec3 dlo, dhi;
  if (kind == LightTreeKind::Directional) {
    dlo = tree.lo(c);
    dhi = tree.hi(c);
    if (enclosure && enclosure->blocks(g.lo, g.hi, dlo, dhi)) return 0.f;
  } else {
    dlo = tree.lo(c) - g.hi;
    dhi = tree.hi(c) - g.lo;
  }
  float cos_x = 1.f;
  if (!g.any_transmits) {
    float cm = widen_cos(widen_by_cone(max_cos_to_box(g.axis, dlo, dhi), g.cos_half));
    if (!(cm > 0.f)) return 0.f;  // every light is below every receiver's hemisphere
    cos_x = g.all_lambertian ? std::min(1.f, cm) : 1.f;
  }
  float geo = 1.f, cos_y = 1.f;
  if (kind != LightTreeKind::Directional) {
    const float d2 = distance2_to_box(Vec3(0.f), dlo, dhi) * kDist2Slack;
    if (tree.cos_half(c) > -1.f) {
      // Directions from the lights toward the receivers against the emission cone (oriented
      // lights; omni ones with a cone send nothing below their planes).
      float cy = max_cos_to_box(tree.axis(c), -dhi, -dlo);
      cos_y = std::max(0.f, widen_cos(widen_by_cone(cy, tree.cos_half(c))));
      if (cos_y == 0.f) return 0.f;
    }
    geo = d2 > 0.f ? (kind == LightTreeKind::Oriented ? cos_y : 1.f) / d2 : kInfinity;
  }
  // Glossy VPL clusters: their split, off-mirror bound toward the whole gather cluster.
  const float w = glossy_node_weight(tree, c, -dhi, -dlo, cos_y);
  float term = cos_x * geo;
  // The point-VPL kernel bounds G_b = min(G, b) for surface and oriented VPLs: with Lambertian
  // receivers (A holds f itself) the entry is at most A b I.
  if (kind == LightTreeKind::Oriented && g.all_lambertian) term = std::min(term, g_bound);
  return w * g.strength * term * kBoundSlack;
}

struct PairEntry {
  float bound;
  uint32_t g, c;
  RGB estimate;   // rep_value scaled by A_G / a_g and W_C / w_c
  RGB rep_value;  // w_g M(g, c) V(g, c) of the representatives
  bool operator<(const PairEntry& o) const { return bound < o.bound; }
};

}  // namespace

MultidimensionalLightcuts::MultidimensionalLightcuts(const MDLCOptions& opt) : opt_(opt) {
  if (!(opt_.threshold >= 0.f && opt_.threshold < 1.f))
    fail("mdlc: parameter 'threshold' = {} must be in [0, 1) (a fraction of the pixel's total, e.g. 0.02)",
         opt_.threshold);
  if (opt_.max_cut < 0)
    fail("mdlc: parameter 'max_cut' = {} must be at least 1 (or 0: {} per receiver sample)", opt_.max_cut,
         MDLCOptions::kPairsPerSample);
}

void MultidimensionalLightcuts::prepare(const Scene& scene, const VPLSet& vpls) {
  tree_.build(scene, vpls, hash_combine(opt_.seed, hash_vpl_set(vpls)));
}

std::string MultidimensionalLightcuts::to_string() const {
  const std::string cap = opt_.max_cut > 0 ? std::to_string(opt_.max_cut)
                                           : fmt::format("{} per receiver sample", MDLCOptions::kPairsPerSample);
  return fmt::format("multidimensional lightcuts (threshold {}, max_cut {}; {})", opt_.threshold, cap,
                     tree_.stats().to_string());
}

RGB MultidimensionalLightcuts::shade_pixel(const Scene& scene, const std::vector<GatherSample>& samples,
                                           const VPLSet& vpls, const VPLKernel& kernel, MDLCCounts& counts) const {
  thread_local GatherTree gt;
  thread_local std::vector<PairEntry> heap;
  gt.pts.clear();
  heap.clear();
  const float b = kernel_g_bound(kernel);
  const SceneEnclosure* enclosure = scene.enclosure().any_closed() ? &scene.enclosure() : nullptr;
  uint64_t key = samples.size();
  for (uint32_t i = 0; i < samples.size(); ++i) {
    const GatherSample& s = samples[i];
    const ReceiverBounds rb = make_receiver_bounds(s.r, kernel);
    GatherPoint p;
    p.x = rb.x;
    p.n = rb.n_side;
    p.a = s.weight.max_component() * rb.m;
    p.lambertian = rb.lambertian;
    p.transmits = !rb.lambertian && !rb.reflect_only;
    p.max_vpl_depth = rb.max_vpl_depth;
    p.sample = i;
    key = hash_combine(key, std::bit_cast<uint32_t>(p.x.x) ^ (uint64_t(std::bit_cast<uint32_t>(p.x.z)) << 32));
    if (p.a > 0.f && std::isfinite(p.a)) gt.pts.push_back(p);  // a_i = 0: it receives nothing
  }
  if (gt.pts.empty()) return RGB(0.f);
  gt.build(hash_combine(opt_.seed, key));
  counts.gather_nodes += gt.nodes.size();

  double sum[3] = {0, 0, 0};
  uint64_t pairs = 0, rays = 0;
  auto add = [&](const RGB& v, double sign) {
    sum[0] += sign * double(v.r);
    sum[1] += sign * double(v.g);
    sum[2] += sign * double(v.b);
  };
  // w_g M(g, j) V(g, j) for gather point g and VPL j: one shadow ray when the entry is not 0.
  auto entry = [&](uint32_t g, uint32_t j) {
    const GatherSample& s = samples[gt.pts[g].sample];
    KernelEval e = kernel.eval_index(scene, s.r, vpls, j);
    if (!e.valid()) return RGB(0.f);
    ++rays;
    if (scene.occluded(e.shadow)) return RGB(0.f);
    return s.weight * e.value;
  };
  // Puts pair (g, c) into the cut; `parent` lends its value when the representatives match.
  auto visit = [&](uint32_t gn, uint32_t c, const PairEntry* parent) {
    const GatherNode& g = gt.nodes[gn];
    const bool exact = g.leaf() && tree_.is_leaf(c);
    const float bound = pair_bound(g, tree_, c, b, enclosure);
    if (!(bound > 0.f)) return;  // provably zero (exact pairs included: the bound covers them)
    ++pairs;
    const uint32_t rg = g.rep, rc = tree_.rep(c);
    RGB value = parent && gt.nodes[parent->g].rep == rg && tree_.rep(parent->c) == rc ? parent->rep_value
                                                                                       : entry(rg, rc);
    if (exact) {
      add(value, 1.0);
      return;
    }
    const float w_c = tree_.light_weight(rc), a_g = gt.pts[rg].a;
    const float scale = w_c > 0.f && a_g > 0.f ? (tree_.weight(c) / w_c) * (g.strength / a_g) : 0.f;
    PairEntry e{bound, gn, c, value * scale, value};
    add(e.estimate, 1.0);
    heap.push_back(e);
    std::push_heap(heap.begin(), heap.end());
  };

  for (int k = 0; k < kLightTreeKinds; ++k)
    if (uint32_t root = tree_.root(LightTreeKind(k)); root != LightTree::kNone) visit(0, root, nullptr);
  const double threshold = double(opt_.threshold);
  const uint64_t max_pairs =
      opt_.max_cut > 0 ? uint64_t(opt_.max_cut) : uint64_t(MDLCOptions::kPairsPerSample) * samples.size();
  while (!heap.empty() && pairs < max_pairs) {
    const double total = 0.212671 * sum[0] + 0.715160 * sum[1] + 0.072169 * sum[2];
    if (double(heap.front().bound) <= threshold * total) break;
    std::pop_heap(heap.begin(), heap.end());
    const PairEntry e = heap.back();
    heap.pop_back();
    add(e.estimate, -1.0);
    --pairs;
    const GatherNode& g = gt.nodes[e.g];
    // Split the side that is larger relative to the distance between the clusters (Walter et
    // al. 2006): box diagonals over the centre distance, normal spread counted as an angle;
    // directional clusters are directions already. Never a leaf side.
    bool split_light;
    if (g.leaf()) {
      split_light = true;
    } else if (tree_.is_leaf(e.c)) {
      split_light = false;
    } else {
      const Vec3 &clo = tree_.lo(e.c), &chi = tree_.hi(e.c);
      const float g_spread = g.cos_half <= -1.f ? 2.f : 1.f - g.cos_half;
      float ge, le;
      if (tree_.kind(e.c) == LightTreeKind::Directional) {
        ge = g_spread;
        le = length(chi - clo);
      } else {
        const float dist = std::max(length((clo + chi) * 0.5f - (g.lo + g.hi) * 0.5f), 1e-6f);
        const float c_spread = tree_.kind(e.c) == LightTreeKind::Oriented && tree_.cos_half(e.c) > -1.f
                                   ? 1.f - tree_.cos_half(e.c)
                                   : 0.f;
        ge = length(g.hi - g.lo) / dist + g_spread;
        le = length(chi - clo) / dist + c_spread;
      }
      split_light = le >= ge;
    }
    if (split_light) {
      visit(e.g, tree_.left(e.c), &e);
      visit(e.g, tree_.right(e.c), &e);
    } else {
      const uint32_t l = g.left, r = g.right;
      visit(l, e.c, &e);
      visit(r, e.c, &e);
    }
  }
  double err = 0;
  for (const PairEntry& e : heap) err += double(e.bound);
  counts.error_bound += err;
  counts.shadow_rays += rays;
  counts.pairs += pairs;
  return RGB(float(std::max(0.0, sum[0])), float(std::max(0.0, sum[1])), float(std::max(0.0, sum[2])));
}

}  // namespace ml
