// Instant radiosity with a whole-image evaluator (MRCS §6.3, LightSlice §6.4, importance
// caching §6.6; matrix_evaluator.h): the pass loop for evaluator=mrcs|lightslice|
// importance-caching. Sample index by sample index, every pixel's camera path is traced to its
// receiver with the per-pixel loop's random numbers (pixel_sampler(seed, pixel, sample)), so
// emission and direct light by NEE are exactly those of the per-receiver path; the receivers
// of the whole image then go to shade_all() and each pixel adds L + beta * (VPL light).
// Deterministic for any thread count: pixels write only their own slots and shade_all's
// randomness depends only on (seed, pass, sample index).
#include <algorithm>

#include "core/parallel.h"
#include "integrators/instant_radiosity.h"
#include "render/image_sample_sums.h"
#include "render/pixel_loop.h"

namespace ml {

void InstantRadiosity::render_pass_matrix(const Scene& scene, const RenderOptions& opt, int pass, const VPLSet& set,
                                          int first_sample, int spp, Film& film, RenderStats& stats,
                                          const ProgressFn& progress) {
  const int w = film.width(), h = film.height();
  const size_t n = size_t(w) * size_t(h);
  std::vector<Receiver> receivers(n);
  std::vector<Vec2> film_pos(n);
  std::vector<uint8_t> valid(n, 0);
  std::vector<RGB> L(n), beta(n), vpl_light;
  std::vector<uint32_t> slot;
  ImageSampleSums sums(w, h);
  ShadeCounts counts;
  for (int s = first_sample; s < first_sample + spp; ++s) {
    parallel_for(size_t(h), 1, [&](size_t y0, size_t y1) {
      for (size_t y = y0; y < y1; ++y) {
        LocalCounts lc;
        for (int x = 0; x < w; ++x) {
          const size_t p = y * size_t(w) + size_t(x);
          Sampler sampler = pixel_sampler(opt.seed, x, int(y), w, s);
          Vec2 off = sample_pixel_filter(scene.film, sampler.next_2d());
          Vec2 lens = sampler.next_2d();
          film_pos[p] = Vec2(float(x) + 0.5f + off.x, float(y) + 0.5f + off.y);
          Ray ray = scene.camera.generate_ray(film_pos[p], lens);
          ++lc.camera_rays;
          valid[p] = trace_receiver(scene, ray, sampler, lc, receivers[p], L[p], beta[p]) ? 1 : 0;
        }
        lc.flush(stats);
      }
    });
    // The rows of this sample index, in pixel order.
    ImageReceivers rec;
    rec.width = w;
    rec.height = h;
    slot.clear();
    for (size_t p = 0; p < n; ++p)
      if (valid[p]) {
        rec.receivers.push_back(receivers[p]);
        rec.pixel.push_back(film_pos[p]);
        slot.push_back(uint32_t(p));
      }
    ShadeCounts sc;
    const uint64_t seed = hash_combine(hash_combine(opt.seed, uint64_t(pass) + 1), uint64_t(s));
    matrix_evaluator_->shade_all(scene, rec, set, *kernel_, seed, vpl_light, sc, stats);
    counts.add(sc);
    std::vector<RGB> sample = L;
    for (size_t k = 0; k < slot.size(); ++k) sample[slot[k]] += beta[slot[k]] * vpl_light[k];
    LocalCounts lc;
    for (size_t p = 0; p < n; ++p) sums.add(p, sample[p], lc);
    lc.flush(stats);
    if (progress) progress(double(s - first_sample + 1) / double(spp));
  }
  sums.add_to(film);
  // The same figures as the per-pixel loop (bounding shares not weighted by the camera path's
  // throughput, as with reconstruction cuts: exact for receivers seen directly).
  stats.shadow_rays += counts.shadow_rays;
  pass_sum_.add(counts);
}

}  // namespace ml
