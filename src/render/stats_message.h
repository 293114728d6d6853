// RenderStats as text, so that MPI ranks can send theirs to rank 0, which sums them.
#pragma once
#include <string>

#include "render/stats.h"

namespace ml {

std::string serialize_stats(const RenderStats& s);
// Adds the counters and stage seconds of `text` to `into` (method figures stay `into`'s own:
// they are ratios and per-pass sizes, not sums). Throws ml::Error on malformed text.
void add_stats_message(RenderStats& into, const std::string& text);

}  // namespace ml
