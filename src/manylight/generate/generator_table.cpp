// The generator rows (stages.h). A new generator: its file and one row here.
#include "manylight/generate/camera_vpls.h"
#include "manylight/generate/metropolis.h"
#include "manylight/generate/random_walk.h"
#include "manylight/generate/rejection.h"

namespace ml {

const std::vector<StageRow<VPLGenerator>>& generator_table() {
  static const std::vector<StageRow<VPLGenerator>> table = {
      {"random-walk", "light paths by random walks, a VPL at every vertex (Keller 1997; §4.1, Eq. 6)", "",
       &random_walk_params, &create_random_walk_generator},
      {"rejection", "random-walk VPLs kept by their estimated image contribution (Georgiev & Slusallek 2010; §4.2.1, Eq. 7)",
       "", &rejection_params, &create_rejection_generator},
      {"camera", "VPLs at camera sub-paths' second vertices, MIS-weighted with light paths (Segovia et al. 2006; §4.2.3)",
       "", &camera_vpl_params, &create_camera_vpl_generator},
      {"metropolis", "VPLs from Metropolis chains over light paths, equal image flux (Segovia et al. 2007; §4.2.2)", "",
       &metropolis_params, &create_metropolis_generator},
  };
  return table;
}

}  // namespace ml
