#include "render/stats_message.h"

#include <cstdlib>
#include <sstream>

#include <fmt/format.h>

#include "core/error.h"

namespace ml {

std::string serialize_stats(const RenderStats& s) {
  std::string out = fmt::format("c {} {} {} {} {}\n", s.camera_rays.load(), s.closest_rays.load(), s.shadow_rays.load(),
                                s.samples.load(), s.rejected_samples.load());
  for (const auto& [k, v] : s.seconds) out += fmt::format("s {} {}\n", k, v);
  return out;
}

void add_stats_message(RenderStats& into, const std::string& text) {
  std::istringstream in(text);
  std::string kind;
  while (in >> kind) {
    if (kind == "c") {
      uint64_t c[5];
      for (uint64_t& v : c)
        if (!(in >> v)) fail("statistics message: bad counters");
      into.camera_rays += c[0];
      into.closest_rays += c[1];
      into.shadow_rays += c[2];
      into.samples += c[3];
      into.rejected_samples += c[4];
    } else if (kind == "s") {
      std::string name;
      double v = 0;
      if (!(in >> name >> v)) fail("statistics message: bad stage seconds");
      into.add_seconds(name, v);
    } else {
      fail("statistics message: unknown line '{}'", kind);
    }
  }
}

}  // namespace ml
