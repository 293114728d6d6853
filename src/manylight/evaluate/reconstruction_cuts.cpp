#include "manylight/evaluate/reconstruction_cuts.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

#include "core/error.h"
#include "core/parallel.h"

namespace ml {

namespace {

// The four corner samples' final cuts of one block, merged into one list sorted by node, with
// prefix counts per corner, so that what the corners say about a subtree (a node range) takes
// one binary search instead of eight (the queries were a quarter of a reconstructed pixel's
// time). Built once per block and shared by the block's pixels.
class BlockHint final : public VisibilityHint {
 public:
  BlockHint(const LightTree& tree, const std::array<const std::vector<CutRecord>*, 4>& corners) : tree_(tree) {
    size_t n = 0;
    for (const auto* c : corners) n += c->size();
    entries_.reserve(n);
    for (uint8_t k = 0; k < 4; ++k)
      for (const CutRecord& r : *corners[k]) entries_.push_back(Entry{r.node, k, r.visibility});
    std::sort(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) { return a.node < b.node; });
    nodes_.resize(n);
    prefix_.resize(n + 1);
    prefix_[0] = Prefix{};
    std::array<int32_t, 4> last{-1, -1, -1, -1};
    for (size_t i = 0; i < n; ++i) {
      const Entry& e = entries_[i];
      nodes_[i] = e.node;
      Prefix p = prefix_[i];
      p.before = last;
      prefix_[i] = p;  // `before` of position i: each corner's last record at a smaller index
      p.visible[e.corner] += e.visibility == 1;
      p.occluded[e.corner] += e.visibility == 0;
      p.none[e.corner] += e.visibility < 0;
      last[e.corner] = int32_t(i);
      prefix_[i + 1] = p;
    }
    prefix_[n].before = last;
  }

  // 1 when every corner saw the subtree of `node` visible, 0 when every corner saw it occluded
  // — through its records inside the subtree, or the one record above it — and -1 when a
  // corner has nothing to say (culled it, or its representative sent nothing) or they differ.
  int visibility(uint32_t node) const override {
    const uint32_t end = tree_.subtree_end(node);
    const size_t i0 = size_t(std::lower_bound(nodes_.begin(), nodes_.end(), node) - nodes_.begin());
    const size_t i1 = size_t(std::lower_bound(nodes_.begin() + long(i0), nodes_.end(), end) - nodes_.begin());
    const Prefix &a = prefix_[i0], &b = prefix_[i1];
    uint32_t vis = 0, occ = 0;
    for (int k = 0; k < 4; ++k) {
      uint32_t v = b.visible[k] - a.visible[k], o = b.occluded[k] - a.occluded[k];
      if (b.count(k) == a.count(k)) {  // no record inside the subtree: the corner's cut may hold an ancestor
        const int32_t j = a.before[k];
        if (j < 0 || tree_.subtree_end(nodes_[size_t(j)]) <= node) return -1;
        v = entries_[size_t(j)].visibility == 1;
        o = entries_[size_t(j)].visibility == 0;
      }
      if (v + o == 0) return -1;
      vis += v;
      occ += o;
      if (vis && occ) return -1;  // a shadow boundary: cast the ray
    }
    return vis ? 1 : 0;
  }

 private:
  struct Entry {
    uint32_t node;
    uint8_t corner;
    int8_t visibility;
  };
  struct Prefix {
    std::array<uint32_t, 4> visible{}, occluded{};
    std::array<int32_t, 4> before{};
    // Records of corner k so far, "no ray" ones included: visible + occluded + none.
    std::array<uint32_t, 4> none{};
    uint32_t count(int k) const { return visible[size_t(k)] + occluded[size_t(k)] + none[size_t(k)]; }
  };
  const LightTree& tree_;
  std::vector<Entry> entries_;
  std::vector<uint32_t> nodes_;
  std::vector<Prefix> prefix_;
};

}  // namespace

ReconstructionCuts::ReconstructionCuts(const LightcutsEvaluator& lightcuts, const ReconstructionOptions& opt)
    : lc_(lightcuts), opt_(opt) {
  if (opt_.spacing < 1) fail("reconstruction cuts: parameter 'spacing' = {} must be at least 1", opt_.spacing);
  if (!(opt_.normal_cos >= -1.f && opt_.normal_cos <= 1.f))
    fail("reconstruction cuts: parameter 'normal_cos' = {} must be in [-1, 1]", opt_.normal_cos);
  if (!(opt_.depth_ratio >= 0.f)) fail("reconstruction cuts: parameter 'depth_ratio' = {} must be >= 0", opt_.depth_ratio);
}

bool ReconstructionCuts::alike(const SurfaceInteraction& a, const SurfaceInteraction& o) const {
  if (o.mesh != a.mesh || o.bsdf != a.bsdf || dot(o.ns(), a.ns()) < opt_.normal_cos) return false;
  return std::abs(o.t - a.t) <= opt_.depth_ratio * std::max(o.t, a.t);
}

namespace {

// The pixel indices of a block's four corners in a row-major image `width` pixels wide.
std::array<size_t, 4> corner_pixels(const ReconstructionBlock& b, int width) {
  auto at = [width](int x, int y) { return size_t(y) * size_t(width) + size_t(x); };
  return {at(b.x0, b.y0), at(b.x1, b.y0), at(b.x0, b.y1), at(b.x1, b.y1)};
}

// One shade_cut() per entry: each is one receiver (shade_cut leaves `receivers` to its caller).
void merge_counts(ShadeCounts& into, const std::vector<ShadeCounts>& from) {
  for (const ShadeCounts& c : from) {
    into.add(c);
    into.receivers += 1;
  }
}

void check_grid(const ReceiverGrid& grid) {
  const int w = grid.width, h = grid.height;
  const size_t n = size_t(std::max(w, 0)) * size_t(std::max(h, 0));
  if (w < 1 || h < 1 || grid.receivers.size() != n || grid.valid.size() != n)
    fail("reconstruction cuts: a {}x{} grid needs {} receivers and flags, not {} and {}", w, h, n,
         grid.receivers.size(), grid.valid.size());
}

}  // namespace

void ReconstructionCuts::shade_blocks(const Scene& scene, const ReceiverGrid& grid, const ReconstructionPlan& plan,
                                      const std::vector<size_t>& pixels, const VPLSet& vpls, const VPLKernel& kernel,
                                      std::vector<RGB>& out,
                                      std::vector<ShadeCounts>& counts) const {
  // Pixels listed per block (counting sort by block), so that each block's hint is built once.
  const size_t nb = plan.blocks.size();
  std::vector<size_t> first(nb + 1, 0), by_block(pixels.size());
  for (size_t p : pixels) {
    if (plan.block_of[p] < 0) fail("reconstruction cuts: pixel {} has no block (internal error)", p);
    ++first[size_t(plan.block_of[p]) + 1];
  }
  for (size_t i = 0; i < nb; ++i) first[i + 1] += first[i];
  {
    std::vector<size_t> fill(first.begin(), first.end() - 1);
    for (size_t k = 0; k < pixels.size(); ++k) by_block[fill[size_t(plan.block_of[pixels[k]])]++] = k;
  }
  parallel_for(nb, 4, [&](size_t b0, size_t b1) {
    for (size_t i = b0; i < b1; ++i) {
      if (first[i] == first[i + 1]) continue;
      std::array<const std::vector<CutRecord>*, 4> corners;
      int c = 0;
      for (size_t q : corner_pixels(plan.blocks[i], plan.width))
        corners[size_t(c++)] = &plan.cuts[size_t(plan.slot[q])];
      BlockHint hint(lc_.tree(), corners);
      for (size_t j = first[i]; j < first[i + 1]; ++j) {
        const size_t k = by_block[j], p = pixels[k];
        out[p] = lc_.shade_cut(scene, grid.receivers[p], vpls, kernel, counts[k], nullptr, &hint);
      }
    }
  });
}

std::vector<RGB> ReconstructionCuts::shade(const Scene& scene, const ReceiverGrid& grid, const VPLSet& vpls,
                                           const VPLKernel& kernel, ReconstructionCounts& counts,
                                           std::vector<uint8_t>* is_sample, ReconstructionPlan* keep) const {
  check_grid(grid);
  const int w = grid.width, h = grid.height;
  const size_t n = size_t(w) * size_t(h);
  auto at = [w](int x, int y) { return size_t(y) * size_t(w) + size_t(x); };
  ReconstructionPlan local;
  ReconstructionPlan& plan = keep ? *keep : local;
  plan = ReconstructionPlan{};
  plan.width = w;
  plan.height = h;
  plan.vpls = &vpls;
  plan.vpl_count = vpls.size();

  // Image-space refinement: blocks whose corners differ are split, down to adjacent pixels.
  std::vector<uint8_t> sample(n, 0);
  auto similar = [&](const ReconstructionBlock& b) {
    const std::array<size_t, 4> c = corner_pixels(b, w);
    for (size_t k : c)
      if (!grid.valid[k]) return false;
    for (int k = 1; k < 4; ++k)
      if (!alike(grid.receivers[c[0]].si, grid.receivers[c[k]].si)) return false;
    return true;
  };
  std::function<void(const ReconstructionBlock&)> process = [&](const ReconstructionBlock& b) {
    for (size_t k : corner_pixels(b, w)) sample[k] = 1;
    if (b.x1 - b.x0 <= 1 && b.y1 - b.y0 <= 1) {  // every pixel is a corner
      if (similar(b)) plan.blocks.push_back(b);   // kept for shade_again()'s receivers
      return;
    }
    if (similar(b)) {
      plan.blocks.push_back(b);
      return;
    }
    std::vector<int> xs{b.x0}, ys{b.y0};
    if (b.x1 - b.x0 > 1) xs.push_back((b.x0 + b.x1) / 2);
    if (b.y1 - b.y0 > 1) ys.push_back((b.y0 + b.y1) / 2);
    xs.push_back(b.x1);
    ys.push_back(b.y1);
    for (size_t j = 0; j + 1 < ys.size(); ++j)
      for (size_t i = 0; i + 1 < xs.size(); ++i) process(ReconstructionBlock{xs[i], ys[j], xs[i + 1], ys[j + 1]});
  };
  const int s = opt_.spacing;
  for (int by = 0; by < std::max(h - 1, 1); by += s)
    for (int bx = 0; bx < std::max(w - 1, 1); bx += s)
      process(ReconstructionBlock{bx, by, std::min(bx + s, w - 1), std::min(by + s, h - 1)});
  // Each non-corner pixel belongs to the first agreeing block that holds it; each corner to
  // the first agreeing block it is a corner of (what shade_again() borrows for it).
  plan.block_of.assign(n, -1);
  for (size_t i = 0; i < plan.blocks.size(); ++i) {
    const ReconstructionBlock& b = plan.blocks[i];
    for (int y = b.y0; y <= b.y1; ++y)
      for (int x = b.x0; x <= b.x1; ++x) {
        const bool corner = (x == b.x0 || x == b.x1) && (y == b.y0 || y == b.y1);
        if (plan.block_of[at(x, y)] < 0 && (corner || !sample[at(x, y)])) plan.block_of[at(x, y)] = int32_t(i);
      }
  }

  std::vector<RGB> out(n);
  // Samples: full lightcuts, keeping their cuts.
  std::vector<size_t> samples, pixels;
  plan.slot.assign(n, -1);
  for (size_t p = 0; p < n; ++p) {
    if (!grid.valid[p]) continue;
    if (plan.block_of[p] < 0) sample[p] = 1;  // (every non-corner pixel lies in an agreeing block)
    if (sample[p]) {
      plan.slot[p] = int32_t(samples.size());
      samples.push_back(p);
    } else {
      pixels.push_back(p);
    }
  }
  plan.cuts.resize(samples.size());
  plan.surfaces.resize(samples.size());
  std::vector<ShadeCounts> sc(samples.size());
  parallel_for(samples.size(), 16, [&](size_t b, size_t e) {
    CutResult r;
    for (size_t k = b; k < e; ++k) {
      out[samples[k]] = lc_.shade_cut(scene, grid.receivers[samples[k]], vpls, kernel, sc[k], &r, nullptr);
      plan.cuts[k] = r.cut;
      plan.surfaces[k] = grid.receivers[samples[k]].si;
    }
  });
  // Every other pixel lies in an agreeing block: its own cut, visibility from the block's
  // corners where they agree.
  std::vector<ShadeCounts> pc(pixels.size());
  shade_blocks(scene, grid, plan, pixels, vpls, kernel, out, pc);

  merge_counts(counts.samples, sc);
  merge_counts(counts.reconstructed, pc);
  counts.sample_count += samples.size();
  counts.reconstructed_count += pixels.size();
  if (is_sample) *is_sample = std::move(sample);
  return out;
}

std::vector<RGB> ReconstructionCuts::shade_again(const Scene& scene, const ReceiverGrid& grid,
                                                 const ReconstructionPlan& plan, const VPLSet& vpls,
                                                 const VPLKernel& kernel, ReconstructionCounts& counts) const {
  check_grid(grid);
  if (grid.width != plan.width || grid.height != plan.height || plan.block_of.size() != grid.receivers.size())
    fail("reconstruction cuts: a {}x{} grid cannot reuse the samples of a {}x{} one", grid.width, grid.height,
         plan.width, plan.height);
  // The corner cuts name nodes of the tree built over the plan's VPL set.
  if (&vpls != plan.vpls || vpls.size() != plan.vpl_count)
    fail("reconstruction cuts: the samples were taken with another VPL set ({} VPLs, not {})", plan.vpl_count,
         vpls.size());
  const size_t n = grid.receivers.size();
  // A receiver borrows its block when it is alike all four corners; else it gets a full cut.
  std::vector<size_t> full, pixels;
  for (size_t p = 0; p < n; ++p) {
    if (!grid.valid[p]) continue;
    const int32_t b = plan.block_of[p];
    bool ok = b >= 0;
    if (ok) {
      for (size_t q : corner_pixels(plan.blocks[size_t(b)], plan.width))
        ok = ok && alike(plan.surfaces[size_t(plan.slot[q])], grid.receivers[p].si);
    }
    (ok ? pixels : full).push_back(p);
  }
  std::vector<RGB> out(n);
  std::vector<ShadeCounts> fc(full.size()), pc(pixels.size());
  parallel_for(full.size(), 16, [&](size_t b, size_t e) {
    for (size_t k = b; k < e; ++k)
      out[full[k]] = lc_.shade_cut(scene, grid.receivers[full[k]], vpls, kernel, fc[k], nullptr, nullptr);
  });
  shade_blocks(scene, grid, plan, pixels, vpls, kernel, out, pc);
  merge_counts(counts.samples, fc);
  merge_counts(counts.reconstructed, pc);
  counts.sample_count += full.size();
  counts.reconstructed_count += pixels.size();
  return out;
}

}  // namespace ml
