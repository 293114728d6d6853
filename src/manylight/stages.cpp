#include "manylight/stages.h"

#include <fmt/format.h>

#include "core/error.h"
#include "manylight/compensate/compensation.h"
#include "manylight/evaluate/evaluator.h"
#include "manylight/generate/generator.h"
#include "manylight/kernel/kernel.h"

namespace ml {

template <class T>
const StageRow<T>& find_stage_row(const std::vector<StageRow<T>>& table, const char* what, const std::string& name,
                                  const std::string& origin) {
  for (const StageRow<T>& row : table)
    if (name == row.name || (row.alias && name == row.alias)) return row;
  std::string valid;
  for (const StageRow<T>& row : table) valid += fmt::format("{}'{}'", valid.empty() ? "" : ", ", row.name);
  fail("{}{}unknown {} '{}'; the {}s are {}", origin, origin.empty() ? "" : ": ", what, name, what, valid);
}

template <class T>
std::string describe_stage_table(const std::vector<StageRow<T>>& table, const char* title) {
  std::string out = fmt::format("{}:\n", title);
  for (const StageRow<T>& row : table) {
    out += fmt::format("  {:<22} {}\n", row.name, row.description);
    if (row.needs && *row.needs) out += fmt::format("  {:<22} requires: {}\n", "", row.needs);
    for (const StageParam& p : row.params())
      out += fmt::format("  {:<22}   {} ({}): {}\n", "", p.name, p.default_value, p.description);
  }
  return out;
}

#define ML_STAGE_TABLE(T)                                                                                        \
  template const StageRow<T>& find_stage_row(const std::vector<StageRow<T>>&, const char*, const std::string&, \
                                             const std::string&);                                              \
  template std::string describe_stage_table(const std::vector<StageRow<T>>&, const char*);
ML_STAGE_TABLE(VPLGenerator)
ML_STAGE_TABLE(VPLKernel)
ML_STAGE_TABLE(VPLEvaluator)
ML_STAGE_TABLE(Compensation)
#undef ML_STAGE_TABLE

}  // namespace ml
