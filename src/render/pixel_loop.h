// The loop every per-pixel integrator shares: 16x16 tiles in parallel, one Sampler per
// (pixel, sample index) seeded from the render seed, the filter-distributed film position,
// the camera ray, and the film update. The numbers of sample k of pixel p depend only on
// (sampler kind, seed, p, k): images are identical for any thread count and any split into
// passes. With a QMC sampler the pixel's samples are one scrambled sequence indexed by k, its
// first two dimensions the film position, the next two the lens.
#pragma once
#include <atomic>

#include "core/parallel.h"
#include "core/sampler.h"
#include "render/integrator.h"

namespace ml {

inline constexpr int kTileSize = 16;

inline Sampler pixel_sampler(SamplerKind kind, uint64_t seed, int x, int y, int width, int sample_index) {
  uint64_t pixel = uint64_t(y) * uint64_t(width) + uint64_t(x);
  return Sampler(kind, hash_combine(seed, pixel), uint64_t(sample_index));
}

// li(ray, sampler, counts) -> RGB radiance of one camera sample.
template <typename Li>
void render_pixels(const Scene& scene, const RenderOptions& opt, int first_sample, int spp, Film& film,
                   RenderStats& stats, const ProgressFn& progress, const Li& li) {
  const int w = film.width(), h = film.height();
  const int tiles_x = (w + kTileSize - 1) / kTileSize, tiles_y = (h + kTileSize - 1) / kTileSize;
  const size_t n_tiles = size_t(tiles_x) * size_t(tiles_y);
  std::atomic<size_t> done{0};
  parallel_for(n_tiles, 1, [&](size_t begin, size_t end) {
    for (size_t tile = begin; tile < end; ++tile) {
      LocalCounts counts;
      const int x0 = int(tile % size_t(tiles_x)) * kTileSize, y0 = int(tile / size_t(tiles_x)) * kTileSize;
      for (int y = y0; y < std::min(y0 + kTileSize, h); ++y)
        for (int x = x0; x < std::min(x0 + kTileSize, w); ++x) {
          RGB sum;
          uint32_t n = 0;
          for (int s = first_sample; s < first_sample + spp; ++s) {
            Sampler sampler = pixel_sampler(opt.sampler, opt.seed, x, y, w, s);
            Vec2 off = sample_pixel_filter(scene.film, sampler.next_2d());
            Vec2 lens = sampler.next_2d();
            Ray ray = scene.camera.generate_ray(Vec2(float(x) + 0.5f + off.x, float(y) + 0.5f + off.y), lens);
            ++counts.camera_rays;
            RGB L = li(ray, sampler, counts);
            ++counts.samples;
            if (Film::is_valid_sample(L)) {
              sum += L;
              ++n;
            } else {
              ++counts.rejected;
            }
          }
          film.add_sum(x, y, sum, n);
        }
      counts.flush(stats);
      size_t d = ++done;
      if (progress) progress(double(d) / double(n_tiles));
    }
  });
}

}  // namespace ml
