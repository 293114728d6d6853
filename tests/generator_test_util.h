// Shared by the tests of the §4.2 VPL generators: a view of the Cornell box that most light
// paths miss, renders through a generator, and the unbiasedness check against the path tracer.
#pragma once
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "core/image.h"
#include "image_test_util.h"
#include "integrators/many_light.h"
#include "integrators/path_tracer.h"
#include "io/loaders.h"
#include "render/render_loop.h"

namespace ml::test {

using Extra = std::vector<std::pair<std::string, std::string>>;

// The Cornell box seen through a narrow field of view: a patch of the back wall and floor.
inline Scene narrow_view(int size, float fov = 12.f) {
  Scene s = load_scene(std::string(MANYLIGHT_SHARED_DIR) + "/references/cornell-box/scene.xml");
  s.film.width = s.film.height = size;
  s.camera.fov_deg = fov;
  s.build();
  return s;
}

// Brute force over the generator's VPLs, `passes` passes of `vpls`.
inline Image render_generator(const Scene& s, const std::string& generator, int vpls, int passes, uint64_t seed,
                              RenderStats& stats, const Extra& extra = {}) {
  ParamSet p;
  p.set("generator", generator, "test");
  p.set("evaluator", "brute-force", "test");
  p.set("vpls", std::to_string(vpls), "test");
  p.set("passes", std::to_string(passes), "test");
  for (const auto& [k, v] : extra) p.set(k, v, "test");
  ManyLightIntegrator ir(p);
  RenderOptions opt;
  opt.spp = ir.total_spp(1, false);
  opt.seed = seed;
  return render_scene(s, ir, opt, stats).image;
}

inline Image render_path(const Scene& s, int spp, int max_depth = -1) {
  ParamSet p;
  p.set("max_depth", std::to_string(max_depth), "test");
  PathTracer pt(p);
  RenderOptions opt;
  opt.spp = spp;
  opt.seed = 5;
  RenderStats st;
  return render_scene(s, pt, opt, st).image;
}

inline double mean_luminance(const Image& img) {
  double m = 0;
  for (const RGB& c : img.pixels) m += c.luminance();
  return m / double(img.pixels.size());
}

// The generator's image over `seeds` independent renders against the path tracer on the
// narrow view: the image mean within 3% and 2x2 block means within 8% (the Cornell box has no
// caustics, so with no bound the only error left is noise). A max_depth in `extra` applies to
// both.
inline void expect_unbiased(const std::string& generator, int vpls, int passes, int seeds, const Extra& extra = {}) {
  const Scene s = narrow_view(8);
  int max_depth = -1;
  for (const auto& [k, v] : extra)
    if (k == "max_depth") max_depth = std::stoi(v);
  const Image ref = render_path(s, 4096, max_depth);
  Image sum(8, 8);
  for (int seed = 0; seed < seeds; ++seed) {
    RenderStats st;
    Image img = render_generator(s, generator, vpls, passes, uint64_t(seed) + 1, st, extra);
    for (size_t i = 0; i < sum.pixels.size(); ++i) sum.pixels[i] += img.pixels[i] / float(seeds);
  }
  EXPECT_NEAR(mean_luminance(sum) / mean_luminance(ref), 1.0, 0.03) << generator;
  const Image a = box_downsample(sum, 4), b = box_downsample(ref, 4);
  for (size_t i = 0; i < a.pixels.size(); ++i)
    EXPECT_NEAR(a.pixels[i].luminance() / b.pixels[i].luminance(), 1.0, 0.08) << generator << " block " << i;
}

}  // namespace ml::test
