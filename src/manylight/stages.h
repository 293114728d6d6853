// The name tables of the many-light stages (DESIGN.md; Fig. 14 of the report): generators
// (which VPLs exist, §4), kernels (what one VPL sends to a receiver, §3, §5.4), evaluators
// (which matrix entries are computed, §6) and compensations (what bounding removed, §5).
// Each stage's rows are in its folder (generate/generator_table.cpp, ...): name, one line
// with the report's section, the parameters with their defaults (read from the options
// structs the code uses, so each default is written once), what the row needs of the other
// stages, and its factory. A row checks its own requirements on the assembled pipeline
// (incompatibility()), so nothing outside the row's file names it.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/params.h"

namespace ml {

class VPLGenerator;
class VPLKernel;
class VPLEvaluator;
class Compensation;

struct StageParam {
  std::string name, default_value, description;
};

template <class T>
struct StageRow {
  const char* name;
  const char* description;  // one line, with the report's section
  const char* needs;        // what it needs of the other stages ("" for nothing)
  std::vector<StageParam> (*params)();
  std::unique_ptr<T> (*create)(const ParamSet& params);
  const char* alias = nullptr;  // an older name that still selects the row
};

const std::vector<StageRow<VPLGenerator>>& generator_table();
const std::vector<StageRow<VPLKernel>>& kernel_table();
const std::vector<StageRow<VPLEvaluator>>& evaluator_table();
const std::vector<StageRow<Compensation>>& compensation_table();

// The row called `name` (or its alias) of a table; throws ml::Error naming `what`, where the
// name came from and every valid name otherwise.
template <class T>
const StageRow<T>& find_stage_row(const std::vector<StageRow<T>>& table, const char* what, const std::string& name,
                                  const std::string& origin);

// The pipeline as the rows see it when they check their requirements: the stages' names and
// objects, and the integrator's own max_depth.
struct StagePipeline {
  std::string generator_name, kernel_name, evaluator_name, compensation_name;
  const VPLGenerator* generator = nullptr;
  const VPLKernel* kernel = nullptr;
  const VPLEvaluator* evaluator = nullptr;
  const Compensation* compensation = nullptr;
  int max_depth = -1;
};

// Markdown-free listing of one table for `manylight methods`.
template <class T>
std::string describe_stage_table(const std::vector<StageRow<T>>& table, const char* title);

}  // namespace ml
