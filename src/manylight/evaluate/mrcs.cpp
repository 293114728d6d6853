#include "manylight/evaluate/mrcs.h"

#include <fmt/format.h>

#include <numeric>

#include "core/error.h"
#include "manylight/evaluate/matrix_clustering.h"

namespace ml {

MrcsEvaluator::MrcsEvaluator(const MrcsOptions& o) : o_(o) {
  if (o_.rows < 1) fail("mrcs: rows must be at least 1, not {}", o_.rows);
  if (o_.clusters < 1) fail("mrcs: clusters must be at least 1, not {}", o_.clusters);
}

std::string MrcsEvaluator::to_string() const {
  return fmt::format("MRCS ({} rows, {} clusters)", o_.rows, o_.clusters);
}

void MrcsEvaluator::shade_all(const Scene& scene, const ImageReceivers& rec, const VPLSet& vpls,
                              const VPLKernel& kernel, uint64_t seed, std::vector<RGB>& out, ShadeCounts& counts,
                              RenderStats& stats) const {
  out.assign(rec.size(), RGB(0.f));
  if (rec.size() == 0 || vpls.size() == 0) return;
  PCG32 rng = matrix_rng(seed);

  Timer t;
  std::vector<uint32_t> rows = select_rows(rec, size_t(o_.rows), rng);
  ReducedMatrix R = compute_reduced_matrix(scene, rec.receivers, rows, vpls, kernel, counts);
  stats.add_seconds("mrcs_reduced_matrix", t.seconds());

  t.reset();
  ColumnClusterer clusterer(R, {});
  std::vector<Cluster> clusters = clusterer.cluster(size_t(o_.clusters), rng);
  PCG32 rep_rng = cluster_rng(seed, 0);
  std::vector<Representative> reps = pick_representatives(clusters, clusterer, rep_rng);
  stats.add_seconds("mrcs_clustering", t.seconds());

  t.reset();
  std::vector<uint32_t> targets(rec.size());
  std::iota(targets.begin(), targets.end(), 0u);
  shade_representatives(scene, rec.receivers, targets, reps, vpls, kernel, out, counts);
  stats.add_seconds("mrcs_render", t.seconds());
  stats.values["mrcs_rows"] = double(rows.size());
  stats.values["mrcs_clusters"] = double(reps.size());
}

std::vector<StageParam> mrcs_params() {
  const MrcsOptions d;
  return {{"rows", fmt::format("{}", d.rows), "rows of the reduced matrix (stratified over the image)"},
          {"clusters", fmt::format("{}", d.clusters), "clusters of VPLs, one norm-weighted representative each"}};
}

std::unique_ptr<VPLEvaluator> create_mrcs_evaluator(const ParamSet& p) {
  MrcsOptions o;
  o.rows = get_count_param(p, "rows", o.rows, 1);
  o.clusters = get_count_param(p, "clusters", o.clusters, 1);
  return std::make_unique<MrcsEvaluator>(o);
}

}  // namespace ml
