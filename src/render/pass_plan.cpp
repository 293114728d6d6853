#include "render/pass_plan.h"

#include <algorithm>

#include "core/error.h"

namespace ml {

PassSlot next_pass(const Integrator& integrator, const RenderOptions& opt, int pass, int done_spp) {
  const bool timed = opt.time_limit > 0;
  if (!timed && done_spp >= opt.spp) return PassSlot{pass, done_spp, 0};
  // The same arithmetic as render_scene(): a pass never exceeds what is left.
  const int left = timed ? (1 << 20) : opt.spp - done_spp;
  return PassSlot{pass, done_spp, std::max(1, std::min(integrator.pass_spp(pass, left), left))};
}

std::vector<PassSlot> all_passes(const Integrator& integrator, const RenderOptions& opt) {
  if (opt.time_limit > 0) fail("a time-limited render has no fixed list of passes");
  std::vector<PassSlot> out;
  for (PassSlot s = next_pass(integrator, opt, 0, 0); s.spp > 0;
       s = next_pass(integrator, opt, s.pass + 1, s.first_sample + s.spp))
    out.push_back(s);
  return out;
}

}  // namespace ml
