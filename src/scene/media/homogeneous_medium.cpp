#include <fmt/format.h>

#include "core/error.h"
#include "scene/media/medium.h"

namespace ml {

HomogeneousMedium::HomogeneousMedium(RGB sigma_a, RGB sigma_s, PhaseFunction phase) : Medium(phase), props_{sigma_a, sigma_s} {
  for (const RGB* c : {&sigma_a, &sigma_s})
    if (c->has_negative() || !c->is_finite())
      fail("medium coefficients must be finite and non-negative (sigma_a {} {} {}, sigma_s {} {} {})", sigma_a.r,
           sigma_a.g, sigma_a.b, sigma_s.r, sigma_s.g, sigma_s.b);
}

std::string HomogeneousMedium::to_string() const {
  const RGB &a = props_.sigma_a, &s = props_.sigma_s;
  return fmt::format("homogeneous medium (sigma_a {} {} {}, sigma_s {} {} {}, phase {})", a.r, a.g, a.b, s.r, s.g, s.b,
                     phase().to_string());
}

}  // namespace ml
