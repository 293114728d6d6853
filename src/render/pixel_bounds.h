// A rectangle of film pixels, [x0, x1) x [y0, y1) as pbrt's --pixelbounds: what a farm part
// (--pixel-bounds) or an MPI rank's band renders. Pixel samples depend on the pixel's place on
// the whole film (pixel_loop.h), so a pixel rendered inside bounds equals the same pixel of
// the whole image bit for bit.
#pragma once
#include <cstddef>

namespace ml {

struct PixelBounds {
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  static PixelBounds whole(int w, int h) { return PixelBounds{0, w, 0, h}; }
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  int width() const { return empty() ? 0 : x1 - x0; }
  int height() const { return empty() ? 0 : y1 - y0; }
  size_t area() const { return size_t(width()) * size_t(height()); }
  bool is_whole(int w, int h) const { return x0 == 0 && y0 == 0 && x1 == w && y1 == h; }
  bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
  // Empty bounds stand for the whole film.
  PixelBounds or_whole(int w, int h) const { return empty() ? whole(w, h) : *this; }
  bool operator==(const PixelBounds&) const = default;
};

}  // namespace ml
