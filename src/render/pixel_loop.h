// The loop every per-pixel integrator shares: 16x16 tiles in parallel, one Sampler per
// (pixel, sample index) seeded from the render seed, the filter-distributed film position,
// the camera ray, and the film update. The numbers of sample k of pixel p depend only on
// (sampler kind, seed, p, k): images are identical for any thread count and any split into
// passes. With a QMC sampler the pixel's samples are one scrambled sequence indexed by k, its
// first two dimensions the film position, the next two the lens.
#pragma once
#include <algorithm>
#include <atomic>

#include "core/parallel.h"
#include "core/sampler.h"
#include "render/integrator.h"

namespace ml {

inline constexpr int kTileSize = 16;

// The 16x16 tiles of the film (aligned to multiples of 16) that meet `bounds`, clipped to it.
class TileGrid {
 public:
  explicit TileGrid(const PixelBounds& b)
      : b_(b), tx0_(b.x0 / kTileSize), ty0_(b.y0 / kTileSize), nx_(b.empty() ? 0 : (b.x1 - 1) / kTileSize - tx0_ + 1),
        ny_(b.empty() ? 0 : (b.y1 - 1) / kTileSize - ty0_ + 1) {}
  size_t count() const { return size_t(nx_) * size_t(ny_); }
  PixelBounds tile(size_t i) const {
    const int x0 = (tx0_ + int(i % size_t(nx_))) * kTileSize, y0 = (ty0_ + int(i / size_t(nx_))) * kTileSize;
    return PixelBounds{std::max(x0, b_.x0), std::min(x0 + kTileSize, b_.x1), std::max(y0, b_.y0),
                       std::min(y0 + kTileSize, b_.y1)};
  }

 private:
  PixelBounds b_;
  int tx0_, ty0_, nx_, ny_;
};

inline Sampler pixel_sampler(SamplerKind kind, uint64_t seed, int x, int y, int width, int sample_index) {
  uint64_t pixel = uint64_t(y) * uint64_t(width) + uint64_t(x);
  return Sampler(kind, hash_combine(seed, pixel), uint64_t(sample_index));
}

// li(ray, sampler, counts) -> RGB radiance of one camera sample.
template <typename Li>
void render_pixels(const Scene& scene, const RenderOptions& opt, int first_sample, int spp, Film& film,
                   RenderStats& stats, const ProgressFn& progress, const Li& li) {
  const int w = film.width();
  const TileGrid grid(opt.pixel_bounds.or_whole(w, film.height()));
  std::atomic<size_t> done{0};
  parallel_for(grid.count(), 1, [&](size_t begin, size_t end) {
    for (size_t tile = begin; tile < end; ++tile) {
      LocalCounts counts;
      const PixelBounds t = grid.tile(tile);
      for (int y = t.y0; y < t.y1; ++y)
        for (int x = t.x0; x < t.x1; ++x) {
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
      if (progress) progress(double(d) / double(grid.count()));
    }
  });
}

}  // namespace ml
