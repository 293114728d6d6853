// Instant radiosity with reconstruction cuts (Walter et al. 2005, §5): the pass loop for
// evaluator=lightcuts with reconstruction = spacing > 0. Sample index by sample index, every
// pixel's camera path is traced to its receiver (the same random numbers as the per-pixel
// loop: pixel_sampler(seed, pixel, sample)), the whole grid is shaded by ReconstructionCuts
// (the first sample index of the pass places the samples, the others shade against them), and
// each pixel adds L + beta * (VPL light) to the film. Deterministic for any thread count:
// pixels write only their own slots.
#include <algorithm>

#include "core/parallel.h"
#include "integrators/instant_radiosity.h"
#include "manylight/evaluate/lightcuts.h"
#include "manylight/evaluate/reconstruction_cuts.h"
#include "render/image_sample_sums.h"
#include "render/pixel_loop.h"

namespace ml {

void InstantRadiosity::render_pass_reconstruction(const Scene& scene, const RenderOptions& opt, const VPLSet& set,
                                                  int first_sample, int spp, Film& film, RenderStats& stats,
                                                  const ProgressFn& progress) {
  const auto& lc = dynamic_cast<const LightcutsEvaluator&>(*evaluator_);
  ReconstructionOptions ro;
  ro.spacing = reconstruction_;
  ReconstructionCuts rc(lc, ro);
  const int w = film.width(), h = film.height();
  const size_t n = size_t(w) * size_t(h);
  ReceiverGrid grid;
  grid.width = w;
  grid.height = h;
  grid.receivers.resize(n);
  grid.valid.assign(n, 0);
  std::vector<RGB> L(n), beta(n);
  ImageSampleSums sums(w, h);
  ReconstructionCounts rcounts;
  ReconstructionPlan plan;
  for (int s = first_sample; s < first_sample + spp; ++s) {
    parallel_for(size_t(h), 1, [&](size_t y0, size_t y1) {
      for (size_t y = y0; y < y1; ++y) {
        LocalCounts counts;
        for (int x = 0; x < w; ++x) {
          const size_t p = y * size_t(w) + size_t(x);
          Sampler sampler = pixel_sampler(opt.seed, x, int(y), w, s);
          Vec2 off = sample_pixel_filter(scene.film, sampler.next_2d());
          Vec2 lens = sampler.next_2d();
          Ray ray = scene.camera.generate_ray(Vec2(float(x) + 0.5f + off.x, float(y) + 0.5f + off.y), lens);
          ++counts.camera_rays;
          grid.valid[p] = trace_receiver(scene, ray, sampler, counts, grid.receivers[p], L[p], beta[p]) ? 1 : 0;
        }
        counts.flush(stats);
      }
    });
    // The pass's first sample index places the samples; the others reuse them (Walter's
    // eye rays of a pixel share one set of samples).
    std::vector<RGB> vpl_light = s == first_sample ? rc.shade(scene, grid, set, *kernel_, rcounts, nullptr, &plan)
                                                   : rc.shade_again(scene, grid, plan, set, *kernel_, rcounts);
    LocalCounts counts;
    for (size_t p = 0; p < n; ++p) {
      sums.add(p, grid.valid[p] ? L[p] + beta[p] * vpl_light[p] : L[p], counts);
    }
    counts.flush(stats);
    if (progress) progress(double(s - first_sample + 1) / double(spp));
  }
  sums.add_to(film);

  // The same figures as the per-pixel loop (bounding shares are not weighted by the camera
  // path's throughput here: exact for receivers seen directly).
  for (const ShadeCounts* c : {&rcounts.samples, &rcounts.reconstructed}) {
    stats.shadow_rays += c->shadow_rays;
    pass_sum_.add(*c);
  }
  rc_samples_ += rcounts.sample_count;
  rc_pixels_ += rcounts.sample_count + rcounts.reconstructed_count;
  stats.values["reconstruction_sample_fraction"] = rc_pixels_ ? double(rc_samples_) / double(rc_pixels_) : 0.0;
  const uint64_t reconstructed = rc_pixels_ - rc_samples_;
  stats.values["reconstruction_discarded_per_pixel"] =
      reconstructed ? double(pass_sum_.discarded_clusters) / double(reconstructed) : 0.0;  // samples discard none
}

}  // namespace ml
