// `manylight render` as one of several MPI ranks, or as a farm part (--pixel-bounds,
// --passes-range): the options these add, their checks, and the call into
// render/distributed_render.h. The plain single-process render does not come here.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "io/part_exr.h"
#include "render/render_loop.h"

namespace ml {

struct SplitArgs {
  std::string pixel_bounds;  // "x0,x1,y0,y1"
  std::string passes_range;  // "a:b", "a:" (to the end)
};

struct JobRun {
  bool used = false;  // false: neither MPI nor a part; render with render_scene()
  bool root = true;   // false: an MPI rank other than 0, which writes nothing
  RenderOutput out;
  std::optional<RenderPart> part;  // a farm part: written instead of the image
};

// Renders through render_job() when there are several ranks or a part is asked for.
JobRun render_as_job(const SplitArgs& split, const Scene& scene, Integrator& integrator, const RenderOptions& opt,
                     const std::string& method, const std::vector<std::string>& outputs, RenderStats& stats,
                     const Image* reference);

// "x0,x1,y0,y1" inside a w x h film; throws ml::Error naming the option.
PixelBounds parse_pixel_bounds(const std::string& text, int w, int h);

}  // namespace ml
