// A debug view of where the VPLs went (§4.2): the VPLs of a set as a binary PLY point cloud
// (position, normal, flux, light-path depth, kind, and an 8-bit colour of log flux so that any
// point-cloud viewer shows the bright ones). Directional and light-reference VPLs have no
// position and are left out.
#pragma once
#include <vector>

#include "core/atomic_file.h"
#include "manylight/vpl.h"

namespace ml {

// Returns how many points were written.
size_t write_vpl_points(AtomicFile& file, const std::vector<VPL>& vpls);

}  // namespace ml
