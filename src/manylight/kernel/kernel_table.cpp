// The kernel rows (stages.h). A new kernel: its file and one row here.
#include "manylight/kernel/point_vpl.h"
#include "manylight/kernel/vsl.h"

namespace ml {

const std::vector<StageRow<VPLKernel>>& kernel_table() {
  static const std::vector<StageRow<VPLKernel>> table = {
      {"point", "point VPLs with the bounded geometry term G_b = min(G, b) (Eq. 8, §5 Eq. 9)", "",
       &point_kernel_params, &create_point_kernel},
      {"vsl", "virtual spherical lights: the VPL's flux spread over a sphere, no bound needed (Hasan 2009, §5.4)",
       "an evaluator whose cluster bounds hold for spheres", &vsl_kernel_params, &create_vsl_kernel},
  };
  return table;
}

}  // namespace ml
