// The evaluator rows (stages.h). A new evaluator: its file and one row here.
#include "manylight/evaluate/brute_force.h"
#include "manylight/evaluate/importance_caching.h"
#include "manylight/evaluate/interleaved.h"
#include "manylight/evaluate/lightcuts.h"
#include "manylight/evaluate/lightslice.h"
#include "manylight/evaluate/mrcs.h"
#include "manylight/evaluate/multidimensional_lightcuts.h"
#include "manylight/evaluate/stochastic_lightcuts.h"

namespace ml {

const std::vector<StageRow<VPLEvaluator>>& evaluator_table() {
  static const std::vector<StageRow<VPLEvaluator>> table = {
      {"brute-force", "every VPL with its shadow ray, batched (Eq. 8)", "", &brute_force_params,
       &create_brute_force_evaluator, "brute"},
      {"lightcuts", "per-receiver cuts of a light tree chosen by error bounds; reconstruction cuts (Walter 2005, §6.2)",
       "", &lightcuts_params, &create_lightcuts_evaluator},
      {"stochastic-lightcuts", "bounded cuts, one light sampled per cluster, unbiased (Yuksel 2019, §6.2)", "",
       &stochastic_lightcuts_params, &create_stochastic_lightcuts_evaluator, "stochastic"},
      {"mdlc", "one cut per pixel through gather tree x light tree, over the pixel's samples (Walter 2006, §6.5)",
       "a point kernel (its pair bounds are for points)", &mdlc_params, &create_mdlc_evaluator},
      {"mrcs", "one global VPL clustering from a reduced matrix of sampled rows (Hasan 2007, §6.3)", "",
       &mrcs_params, &create_mrcs_evaluator},
      {"lightslice", "MRCS's global clusters refined per slice of receivers (Ou 2011, §6.4)", "", &lightslice_params,
       &create_lightslice_evaluator},
      {"importance-caching", "VPLs sampled from nearby cached distributions by MIS, unbiased (Georgiev 2012, §6.6)",
       "", &importance_caching_params, &create_importance_caching_evaluator},
      {"interleaved", "pixels of an n x n tile shade n^2 VPL subsets, a geometry-aware filter recombines them "
       "(Keller & Heidrich 2001, Wald 2002, §7.2)", "a point kernel; an inner evaluator that shades one receiver "
       "at a time", &interleaved_params, &create_interleaved_evaluator},
  };
  return table;
}

}  // namespace ml
