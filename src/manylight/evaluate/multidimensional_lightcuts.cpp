#include "manylight/evaluate/multidimensional_lightcuts.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>

#include "core/error.h"
#include "core/rng.h"
#include "manylight/evaluate/gather_tree.h"
#include "manylight/evaluate/lightcut_bounds.h"
#include "manylight/evaluate/lightcuts.h"

namespace ml {

namespace {

struct PairEntry {
  float bound;
  uint32_t g, c;
  RGB estimate;   // rep_value scaled by A_G / a_g and W_C / w_c
  RGB rep_value;  // w_g M(g, c) V(g, c) of the representatives
  float rep_unshadowed;  // lum(w_g M(g, c)): the same with visibility 1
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

void MultidimensionalLightcuts::prepare(const Scene& scene, const VPLSet& vpls, const KernelBounds& bounds) {
  if (bounds.spheres) fail("mdlc: the gather x light pair bounds are for point lights, not virtual spherical lights");
  tree_.build(scene, vpls, hash_combine(opt_.seed, hash_vpl_set(vpls)));
}

int MultidimensionalLightcuts::spp_per_pass(int requested, bool explicit_request) const {
  return opt_.spp > 0 ? opt_.spp : (explicit_request ? std::clamp(requested, 1, 4096) : MDLCOptions::kDefaultSpp);
}

RGB MultidimensionalLightcuts::shade_group(const Scene& scene, const std::vector<GatherSample>& samples,
                                           const VPLSet& vpls, const VPLKernel& kernel, ShadeCounts& counts) const {
  MDLCCounts mc;
  RGB v = shade_pixel(scene, samples, vpls, kernel, mc);
  counts.shadow_rays += mc.shadow_rays;
  counts.cut_size += mc.pairs;
  counts.max_cut_size = std::max(counts.max_cut_size, mc.pairs);
  counts.gather_nodes += mc.gather_nodes;
  return v;
}

void MultidimensionalLightcuts::add_stats(RenderStats& stats) const {
  stats.add_seconds("light_tree", tree_.stats().build_seconds);
  stats.values["light_tree_nodes"] = double(tree_.stats().nodes);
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
    GatherPoint p = make_gather_point(s, i, kernel);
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
  double exact_unshadowed = 0;
  // `unshadowed`: the luminance of the entry with visibility 1.
  auto entry = [&](uint32_t g, uint32_t j, float& unshadowed) {
    const GatherSample& s = samples[gt.pts[g].sample];
    KernelEval e = kernel.eval_index(scene, s.r, vpls, j);
    unshadowed = 0.f;
    if (!e.valid()) return RGB(0.f);
    unshadowed = (s.weight * e.value).luminance();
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
    float unshadowed = 0.f;
    RGB value;
    if (parent && gt.nodes[parent->g].rep == rg && tree_.rep(parent->c) == rc) {
      value = parent->rep_value;
      unshadowed = parent->rep_unshadowed;
    } else {
      value = entry(rg, rc, unshadowed);
    }
    if (exact) {
      add(value, 1.0);
      exact_unshadowed += double(unshadowed);
      return;
    }
    const float w_c = tree_.light_weight(rc), a_g = gt.pts[rg].a;
    const float scale = w_c > 0.f && a_g > 0.f ? (tree_.weight(c) / w_c) * (g.strength / a_g) : 0.f;
    PairEntry e{cluster_error_bound(bound, (value * scale).luminance()), gn, c, value * scale, value, unshadowed};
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
  counts.exact_unshadowed += exact_unshadowed;
  counts.shadow_rays += rays;
  counts.pairs += pairs;
  return RGB(float(std::max(0.0, sum[0])), float(std::max(0.0, sum[1])), float(std::max(0.0, sum[2])));
}

std::vector<StageParam> mdlc_params() {
  const MDLCOptions d;
  return {{"threshold", fmt::format("{}", d.threshold), "refine until every pair's error bound is below this fraction of the pixel's total"},
          {"max_cut", fmt::format("{}", d.max_cut), fmt::format("node pairs per pixel; 0: {} per receiver sample", MDLCOptions::kPairsPerSample)},
          {"spp", fmt::format("{}", d.spp), fmt::format("receiver samples per pixel and pass; 0: --spp when given, else {}", MDLCOptions::kDefaultSpp)}};
}

std::unique_ptr<VPLEvaluator> create_mdlc_evaluator(const ParamSet& p) {
  MDLCOptions o;
  o.threshold = p.get_float("threshold", o.threshold);
  o.max_cut = p.get_int("max_cut", o.max_cut);
  if (p.has("max_cut") && o.max_cut < 1)
    fail("{}: parameter 'max_cut' = {} must be at least 1 (node pairs per pixel; the default is {} per receiver "
         "sample)",
         p.origin("max_cut"), o.max_cut, MDLCOptions::kPairsPerSample);
  o.spp = p.get_int("spp", o.spp);
  if (p.has("spp") && (o.spp < 1 || o.spp > 4096))
    fail("{}: parameter 'spp' = {} must be in [1, 4096] (receiver samples per pixel)", p.origin("spp"), o.spp);
  return std::make_unique<MultidimensionalLightcuts>(o);
}

}  // namespace ml
