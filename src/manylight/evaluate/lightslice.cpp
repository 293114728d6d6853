#include "manylight/evaluate/lightslice.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <numeric>

#include "core/error.h"
#include "core/parallel.h"
#include "manylight/evaluate/matrix_clustering.h"

namespace ml {

namespace {

using Point6 = std::array<float, 6>;

Point6 feature(const Receiver& r, float inv_radius) {
  const Vec3 p = r.si.p * inv_radius, n = r.si.shading.n;
  return {p.x, p.y, p.z, n.x, n.y, n.z};
}

// The kd-split of step 1: deterministic, balanced, and no empty slice.
std::vector<std::vector<uint32_t>> make_slices(const std::vector<Point6>& f, size_t count) {
  std::vector<std::vector<uint32_t>> slices(1);
  slices[0].resize(f.size());
  std::iota(slices[0].begin(), slices[0].end(), 0u);
  while (slices.size() < count) {
    size_t big = 0;
    for (size_t s = 1; s < slices.size(); ++s)
      if (slices[s].size() > slices[big].size()) big = s;
    if (slices[big].size() < 2) break;
    std::vector<uint32_t>& sl = slices[big];
    Point6 lo, hi;
    lo.fill(kInfinity);
    hi.fill(-kInfinity);
    for (uint32_t i : sl)
      for (int d = 0; d < 6; ++d) lo[size_t(d)] = std::min(lo[size_t(d)], f[i][size_t(d)]),
                                   hi[size_t(d)] = std::max(hi[size_t(d)], f[i][size_t(d)]);
    size_t axis = 0;
    for (size_t d = 1; d < 6; ++d)
      if (hi[d] - lo[d] > hi[axis] - lo[axis]) axis = d;
    const auto mid = sl.begin() + ptrdiff_t(sl.size() / 2);
    std::nth_element(sl.begin(), mid, sl.end(), [&](uint32_t a, uint32_t b) {
      return f[a][axis] < f[b][axis] || (f[a][axis] == f[b][axis] && a < b);
    });
    std::vector<uint32_t> right(mid, sl.end());
    sl.erase(mid, sl.end());
    slices.push_back(std::move(right));
  }
  return slices;
}

float dist2(const Point6& a, const Point6& b) {
  float s = 0.f;
  for (size_t d = 0; d < 6; ++d) s += (a[d] - b[d]) * (a[d] - b[d]);
  return s;
}

}  // namespace

LightSliceEvaluator::LightSliceEvaluator(const LightSliceOptions& o) : o_(o) {
  if (o_.slices < 1) fail("lightslice: slices must be at least 1, not {}", o_.slices);
  if (o_.clusters < 1) fail("lightslice: clusters must be at least 1, not {}", o_.clusters);
  if (o_.refined == 0) o_.refined = 2 * o_.clusters;
  if (o_.refined < o_.clusters)
    fail("lightslice: refined ({}) must be at least clusters ({}): refinement only splits clusters", o_.refined,
         o_.clusters);
  if (o_.neighbors < 1) fail("lightslice: neighbors must be at least 1 (the slice itself), not {}", o_.neighbors);
}

std::string LightSliceEvaluator::to_string() const {
  return fmt::format("LightSlice ({} slices, {} global clusters refined to {} per slice over {} neighbouring slices)",
                     o_.slices, o_.clusters, o_.refined, o_.neighbors);
}

void LightSliceEvaluator::shade_all(const Scene& scene, const ImageReceivers& rec, const VPLSet& vpls,
                                    const VPLKernel& kernel, uint64_t seed, std::vector<RGB>& out,
                                    ShadeCounts& counts, RenderStats& stats) const {
  out.assign(rec.size(), RGB(0.f));
  if (rec.size() == 0 || vpls.size() == 0) return;
  PCG32 rng = matrix_rng(seed);

  Timer t;
  const float inv_radius = scene.bounding_radius() > 0.f ? 1.f / scene.bounding_radius() : 1.f;
  std::vector<Point6> f(rec.size());
  for (size_t i = 0; i < rec.size(); ++i) f[i] = feature(rec.receivers[i], inv_radius);
  const std::vector<std::vector<uint32_t>> slices = make_slices(f, size_t(o_.slices));
  const size_t S = slices.size();
  std::vector<uint32_t> rows(S);
  std::vector<Point6> centroid(S);
  for (size_t s = 0; s < S; ++s) {
    rows[s] = slices[s][rng.next_bounded(uint32_t(slices[s].size()))];
    Point6 c{};
    for (uint32_t i : slices[s])
      for (size_t d = 0; d < 6; ++d) c[d] += f[i][d];
    for (size_t d = 0; d < 6; ++d) c[d] /= float(slices[s].size());
    centroid[s] = c;
  }
  ReducedMatrix R = compute_reduced_matrix(scene, rec.receivers, rows, vpls, kernel, counts);
  stats.add_seconds("lightslice_reduced_matrix", t.seconds());

  t.reset();
  ColumnClusterer global(R, {});
  const std::vector<Cluster> global_clusters = global.cluster(size_t(o_.clusters), rng);
  std::vector<std::vector<Representative>> reps(S);
  const size_t k = std::min(S, size_t(o_.neighbors));
  parallel_for(S, 1, [&](size_t s0, size_t s1) {
    for (size_t s = s0; s < s1; ++s) {
      // Row s of R is slice s's representative; its neighbours are the k nearest centroids.
      std::vector<uint32_t> order(S);
      std::iota(order.begin(), order.end(), 0u);
      std::partial_sort(order.begin(), order.begin() + ptrdiff_t(k), order.end(), [&](uint32_t a, uint32_t b) {
        float da = dist2(centroid[a], centroid[s]), db = dist2(centroid[b], centroid[s]);
        return da < db || (da == db && a < b);
      });
      order.resize(k);
      std::sort(order.begin(), order.end());
      PCG32 local_rng = cluster_rng(seed, s);
      ColumnClusterer local(R, order);
      std::vector<Cluster> clusters = global_clusters;
      local.refine(clusters, size_t(o_.refined), local_rng);
      reps[s] = pick_representatives(clusters, local, local_rng);
    }
  });
  stats.add_seconds("lightslice_clustering", t.seconds());

  t.reset();
  double cluster_sum = 0;
  for (size_t s = 0; s < S; ++s) {
    shade_representatives(scene, rec.receivers, slices[s], reps[s], vpls, kernel, out, counts);
    cluster_sum += double(reps[s].size());
  }
  stats.add_seconds("lightslice_render", t.seconds());
  stats.values["lightslice_slices"] = double(S);
  stats.values["lightslice_avg_clusters"] = cluster_sum / double(S);
}

std::vector<StageParam> lightslice_params() {
  const LightSliceOptions d;
  return {{"slices", fmt::format("{}", d.slices), "slices of receivers (6D position + normal kd-split)"},
          {"clusters", fmt::format("{}", d.clusters), "global clusters"},
          {"refined", fmt::format("{}", d.refined), "clusters per slice after refinement (>= clusters); 0: 2 x clusters"},
          {"neighbors", fmt::format("{}", d.neighbors), "slices whose rows refine a slice's clusters, itself included"}};
}

std::unique_ptr<VPLEvaluator> create_lightslice_evaluator(const ParamSet& p) {
  LightSliceOptions o;
  o.slices = get_count_param(p, "slices", o.slices, 1);
  o.clusters = get_count_param(p, "clusters", o.clusters, 1);
  o.refined = get_count_param(p, "refined", o.refined, 0);
  o.neighbors = get_count_param(p, "neighbors", o.neighbors, 1);
  if (o.refined != 0 && o.refined < o.clusters)
    fail("{}: parameter 'refined' = {} must be at least clusters = {}", p.origin("refined"), o.refined, o.clusters);
  return std::make_unique<LightSliceEvaluator>(o);
}

}  // namespace ml
