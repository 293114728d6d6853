#include "manylight/evaluate/gather_tree.h"

#include <algorithm>
#include <cmath>

#include "core/rng.h"

namespace ml {

GatherPoint make_gather_point(const GatherSample& s, uint32_t i, const VPLKernel& kernel) {
  const ReceiverBounds rb = make_receiver_bounds(s.r, kernel);
  GatherPoint p;
  p.x = rb.x;
  p.n = rb.n_side;
  p.a = s.weight.max_component() * rb.m;
  p.lambertian = rb.lambertian;
  p.transmits = !rb.lambertian && !rb.reflect_only;
  p.max_vpl_depth = rb.max_vpl_depth;
  p.sample = i;
  if (p.lambertian) {
    p.rl = 1.f;
    p.rh.fill(0.f);
  } else if (rb.reflect_only && rb.m > 0.f && std::isfinite(rb.m) && std::isfinite(rb.lobe_peak)) {
    p.rl = rb.lambert / rb.m;
    p.banded = rb.lobe_h.back() < rb.lobe_peak;
    for (size_t k = 0; k < p.rh.size(); ++k)
      p.rh[k] = std::min(1.f, (p.banded ? rb.lobe_h[k] : rb.lobe_peak) / rb.m);
    if (p.banded) {
      p.wo = -rb.wo_neg_frame.n;
      p.cos_o = rb.cos_o;
    }
  }
  return p;
}

void GatherTree::build(uint64_t seed) {
  nodes.clear();
  order_.resize(pts.size());
  for (uint32_t i = 0; i < pts.size(); ++i) order_[i] = i;
  AABB box;
  for (const GatherPoint& p : pts) box.expand(p.x);
  c_ = length(box.hi - box.lo);
  seed_ = seed;
  node(0, uint32_t(pts.size()));
}

uint32_t GatherTree::node(uint32_t begin, uint32_t end) {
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
    g.rl = p.rl;
    g.rh = p.rh;
    if (p.banded) {
      g.wo_axis = p.wo;
      g.wo_cos_half = 1.f;
      g.cos_o = p.cos_o;
    }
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
  g.rl = std::max(gl.rl, gr.rl);
  for (size_t k = 0; k < g.rh.size(); ++k) g.rh[k] = std::max(gl.rh[k], gr.rh[k]);
  g.cos_o = std::max(gl.cos_o, gr.cos_o);
  // The wo cone: around the banded members' mean wo, as wide as the farthest (as the normal
  // cone below).
  {
    Vec3 wsum(0.f);
    bool any = false;
    for (uint32_t i = begin; i < end; ++i)
      if (const GatherPoint& p = pts[order_[i]]; p.banded) wsum += p.wo, any = true;
    if (any) {
      const float wl = length(wsum);
      if (wl < 1e-3f) {
        g.wo_axis = Vec3(0, 0, 1);
        g.wo_cos_half = -1.f;
      } else {
        g.wo_axis = wsum / wl;
        float ch = 1.f;
        for (uint32_t i = begin; i < end; ++i)
          if (const GatherPoint& p = pts[order_[i]]; p.banded) ch = std::min(ch, dot(g.wo_axis, p.wo));
        g.wo_cos_half = std::max(-1.f, ch - kCosSlack);
      }
    }
  }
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
  float cos_x = 1.f, cm = 1.f;
  if (!g.any_transmits) {
    cm = widen_cos(widen_by_cone(max_cos_to_box(g.axis, dlo, dhi), g.cos_half));
    if (!(cm > 0.f)) return 0.f;  // every light is below every receiver's hemisphere
    cos_x = g.all_lambertian ? std::min(1.f, cm) : 1.f;
  }
  // Glossy receivers: the split f cos <= m (rl cos + rh[k]), k from the smallest angle a half
  // vector between a member's wo and a direction toward the lights keeps from the normal.
  if (!g.all_lambertian) {
    size_t k = 0;
    if (g.wo_cos_half <= 1.f) {
      const float wo_wi = -widen_cos(widen_by_cone(max_cos_to_box(-g.wo_axis, dlo, dhi), g.wo_cos_half));
      k = receiver_half_band(g.cos_o, cm, wo_wi);
    }
    cos_x = std::min(cos_x, (g.rl * std::min(1.f, cm) + g.rh[k]) * kBoundSlack);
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

}  // namespace ml
