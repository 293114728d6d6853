// Film: per-pixel sums of radiance samples. Pixel filters are applied by importance sampling
// the filter when the camera sample is placed (as pbrt-v4 does), so every sample has weight 1
// and stays inside its own pixel: no splatting across pixels, no locks, and the image does not
// depend on the thread count.
#pragma once
#include <cstdint>
#include <vector>

#include "core/color.h"
#include "core/image.h"
#include "core/vec.h"
#include "scene/scene.h"

namespace ml {

// Offset from the pixel centre, distributed as the filter (box, tent, truncated Gaussian).
Vec2 sample_pixel_filter(const FilmDesc& film, Vec2 u);

class Film {
 public:
  Film(int width, int height);
  int width() const { return w_; }
  int height() const { return h_; }
  // A NaN/Inf or negative sample is counted by the caller and never stored.
  static bool is_valid_sample(const RGB& L) { return L.is_finite() && !L.has_negative(); }
  // Adds a pixel's worth of one pass: `sum` of `n` valid samples. Each pixel is written by one
  // thread per pass, so no synchronisation is needed.
  void add_sum(int x, int y, const RGB& sum, uint32_t n);
  Image image() const;  // the mean of each pixel's samples
  uint64_t samples(int x, int y) const { return px_[size_t(y) * w_ + x].n; }

  // The sums themselves, for checkpoints: a film restored from pixels() continues exactly as
  // the one it came from (the sums add up in the same order).
  struct Pixel {
    double r = 0, g = 0, b = 0;
    uint32_t n = 0;
  };
  const std::vector<Pixel>& pixels() const { return px_; }
  void restore(std::vector<Pixel> px);  // throws unless px has width x height entries

 private:
  int w_, h_;
  std::vector<Pixel> px_;
};

}  // namespace ml
