// The passes of a render, as the render loop (render_loop.cpp) makes them: pass k takes
// pass_spp(k, left) samples, starting where pass k-1 ended. A pure function of the integrator
// and the options, so any process can say which samples pass k renders without rendering
// the ones before it: what MPI ranks, farm parts (--passes-range) and --resume rely on.
#pragma once
#include <vector>

#include "render/integrator.h"

namespace ml {

struct PassSlot {
  int pass = 0;
  int first_sample = 0;  // samples per pixel rendered before this pass
  int spp = 0;
};

// The pass after `done_spp` samples in `pass` passes; spp 0 when a render without a time
// limit is complete.
PassSlot next_pass(const Integrator& integrator, const RenderOptions& opt, int pass, int done_spp);

// Every pass of a render without a time limit.
std::vector<PassSlot> all_passes(const Integrator& integrator, const RenderOptions& opt);

}  // namespace ml
