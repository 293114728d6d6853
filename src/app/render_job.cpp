#include "app/render_job.h"

#include <filesystem>

#include "core/error.h"
#include "core/params.h"
#include "render/comm.h"
#include "render/distributed_render.h"
#include "render/pass_plan.h"

namespace ml {

namespace {

int parse_count(const std::string& s, const char* flag, const std::string& whole) {
  const int v = parse_non_negative_int(s);
  if (v < 0) fail("{} '{}': '{}' is not a non-negative integer", flag, whole, s);
  return v;
}

}  // namespace

PixelBounds parse_pixel_bounds(const std::string& text, int w, int h) {
  std::vector<int> v;
  size_t start = 0;
  for (;;) {
    const size_t comma = text.find(',', start);
    v.push_back(parse_count(text.substr(start, comma - start), "--pixel-bounds", text));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (v.size() != 4) fail("--pixel-bounds '{}': give x0,x1,y0,y1 (four integers)", text);
  const PixelBounds b{v[0], v[1], v[2], v[3]};
  if (b.empty() || b.x1 > w || b.y1 > h)
    fail("--pixel-bounds '{}': pixels [{},{}) x [{},{}) are empty or not inside the {}x{} film", text, b.x0, b.x1, b.y0,
         b.y1, w, h);
  return b;
}

JobRun render_as_job(const SplitArgs& sa, const Scene& scene, Integrator& integrator, const RenderOptions& opt,
                     const std::string& method, const std::vector<std::string>& outputs, RenderStats& stats,
                     const Image* reference) {
  Comm& comm = world();
  const bool part = !sa.pixel_bounds.empty() || !sa.passes_range.empty();
  JobRun run;
  if (!part && comm.size() == 1) return run;
  run.used = true;
  const int w = scene.film.width, h = scene.film.height;
  JobSplit split;
  int total_passes = 0;
  if (part) {
    if (opt.time_limit > 0) fail("--pixel-bounds / --passes-range: a part needs a fixed pass count, not --time-limit");
    if (!opt.checkpoint.empty() || opt.resume)
      fail("--pixel-bounds / --passes-range: a part is not checkpointed (render a smaller part instead)");
    if (outputs.size() != 1 || std::filesystem::path(outputs[0]).extension() != ".exr")
      fail("--pixel-bounds / --passes-range: give one output, -o PART.exr (a part holds sums, not an image)");
    if (!sa.pixel_bounds.empty()) {
      split.bounds = parse_pixel_bounds(sa.pixel_bounds, w, h);
      if (!integrator.pixels_independent() && !split.bounds.is_whole(w, h))
        fail("--pixel-bounds: method '{}' shades the whole image at once (its pixels depend on other pixels: "
             "the whole-image evaluators MRCS, LightSlice, importance caching and reconstruction cuts, "
             "screen-space and local compensation), so a part of the film would not equal that part of the whole image; split it with "
             "--passes-range instead",
             method);
    }
    total_passes = int(all_passes(integrator, opt).size());
    split.pass_end = total_passes;
    if (!sa.passes_range.empty()) {
      const size_t colon = sa.passes_range.find(':');
      if (colon == std::string::npos) fail("--passes-range '{}': give a:b (passes a to b-1) or a: (to the end)", sa.passes_range);
      split.pass_begin = parse_count(sa.passes_range.substr(0, colon), "--passes-range", sa.passes_range);
      const std::string end = sa.passes_range.substr(colon + 1);
      if (!end.empty()) split.pass_end = parse_count(end, "--passes-range", sa.passes_range);
      if (split.pass_begin >= split.pass_end || split.pass_end > total_passes)
        fail("--passes-range '{}': the render has passes 0:{} ({} spp); a:b needs a < b <= {}", sa.passes_range,
             total_passes, opt.spp, total_passes);
    }
    split.keep_layers = split.pass_begin > 0;
    if (split.keep_layers &&
        double(split.pass_end - split.pass_begin) * double(split.bounds.or_whole(w, h).area()) > kMaxPartPixelPasses)
      fail("--passes-range '{}': a part that starts after pass 0 keeps every pass ({} x {} pixels), more than a part "
           "may hold (2^30 pixel-passes); split it into smaller parts",
           sa.passes_range, split.pass_end - split.pass_begin, split.bounds.or_whole(w, h).area());
  }
  JobResult r = render_job(scene, integrator, opt, split, stats, comm, reference);
  run.root = r.root;
  if (!r.root) return run;
  run.out = std::move(r.out);
  if (part) {
    RenderPart p;
    p.fingerprint = opt.fingerprint;
    p.method = method;
    p.width = w;
    p.height = h;
    p.bounds = split.bounds.or_whole(w, h);
    p.pass_begin = r.pass_begin;
    p.pass_end = r.pass_end;
    p.total_passes = total_passes;
    p.total_spp = opt.spp;
    if (p.pass_begin == 0) {
      for (int y = p.bounds.y0; y < p.bounds.y1; ++y)
        for (int x = p.bounds.x0; x < p.bounds.x1; ++x) p.sums.push_back(r.sums[size_t(y) * size_t(w) + size_t(x)]);
    } else {
      p.layers = std::move(r.layers);
    }
    run.part = std::move(p);
  }
  return run;
}

}  // namespace ml
