// Matrix row-column sampling (Hašan, Pellacini, Bala 2007; §6.3 of the report): one global
// clustering of the VPLs for the whole image, from a reduced matrix R of a few hundred rows.
//   1. rows: receivers stratified over the image (one random receiver per cell of a grid);
//   2. R = those rows x every VPL, visibility included (batched shadow rays), rows in parallel;
//   3. the columns of R are clustered into c clusters by the paper's two-phase algorithm
//      (sampling clustering into c/2, then top-down splitting of the costliest cluster);
//   4. one representative per cluster, drawn with probability proportional to its column
//      norm (RGB channels jointly) and weighted by (cluster norm sum) / (its norm);
//   5. every receiver is shaded by the c weighted representatives, each with a shadow ray.
// Given the clustering the estimate is unbiased for every receiver; with c = n it is Eq. 8.
// Stats: seconds "mrcs_reduced_matrix", "mrcs_clustering", "mrcs_render"; values
// "mrcs_rows", "mrcs_clusters".
#pragma once
#include <memory>
#include "manylight/evaluate/matrix_evaluator.h"
#include "manylight/stages.h"

namespace ml {

struct MrcsOptions {
  int rows = 300;       // rows of the reduced matrix (fewer when cells of the grid are empty)
  int clusters = 1000;  // clusters (representatives); min(clusters, VPLs) are used
};

class MrcsEvaluator final : public MatrixEvaluator {
 public:
  explicit MrcsEvaluator(const MrcsOptions& o);
  void shade_all(const Scene& scene, const ImageReceivers& rec, const VPLSet& vpls, const VPLKernel& kernel,
                 uint64_t seed, std::vector<RGB>& out, ShadeCounts& counts, RenderStats& stats) const override;
  std::string to_string() const override;
  const MrcsOptions& options() const { return o_; }
  double bytes_per_vpl() const override { return 3.0 * sizeof(float) * o_.rows + 64.0; }  // the reduced matrix

 private:
  MrcsOptions o_;
};

// The evaluator row `mrcs`: rows, clusters.
std::unique_ptr<VPLEvaluator> create_mrcs_evaluator(const ParamSet& params);
std::vector<StageParam> mrcs_params();

}  // namespace ml
