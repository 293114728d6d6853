#include "render/film.h"

#include <cmath>

#include "core/error.h"

namespace ml {

namespace {
// Inverse CDF of the tent on [-r, r].
float sample_tent(float u, float r) {
  if (u < 0.5f) return r * (std::sqrt(2.f * u) - 1.f);
  return r * (1.f - std::sqrt(2.f - 2.f * u));
}
// Inverse CDF of a Gaussian truncated to [-r, r], by bisection on the closed-form CDF (erf):
// exact for the truncated filter and independent of any rejection loop.
float sample_truncated_gaussian(float u, float sigma, float r) {
  const double s = double(sigma) * std::sqrt(2.0);
  const double c_lo = std::erf(-r / s), c_hi = std::erf(r / s);
  const double target = c_lo + double(u) * (c_hi - c_lo);
  double lo = -r, hi = r;
  for (int i = 0; i < 40; ++i) {
    double mid = 0.5 * (lo + hi);
    if (std::erf(mid / s) < target) lo = mid;
    else hi = mid;
  }
  return float(0.5 * (lo + hi));
}
}  // namespace

Vec2 sample_pixel_filter(const FilmDesc& film, Vec2 u) {
  switch (film.filter) {
    case FilterKind::Box: return {(2.f * u.x - 1.f) * film.filter_radius, (2.f * u.y - 1.f) * film.filter_radius};
    case FilterKind::Tent: return {sample_tent(u.x, film.filter_radius), sample_tent(u.y, film.filter_radius)};
    case FilterKind::Gaussian:
      return {sample_truncated_gaussian(u.x, film.gaussian_stddev, film.filter_radius),
              sample_truncated_gaussian(u.y, film.gaussian_stddev, film.filter_radius)};
  }
  return {0, 0};
}

Film::Film(int width, int height) : w_(width), h_(height), px_(size_t(width) * size_t(height)) {}

void Film::restore(std::vector<Pixel> px) {
  if (px.size() != px_.size()) fail("film: {} pixels restored into a {} x {} film", px.size(), w_, h_);
  px_ = std::move(px);
}

void Film::add_sum(int x, int y, const RGB& sum, uint32_t n) {
  Pixel& p = px_[size_t(y) * w_ + x];
  p.r += sum.r;
  p.g += sum.g;
  p.b += sum.b;
  p.n += n;
}

Image Film::image() const {
  Image img(w_, h_);
  for (size_t i = 0; i < px_.size(); ++i) {
    const Pixel& p = px_[i];
    if (p.n) img.pixels[i] = RGB(float(p.r / p.n), float(p.g / p.n), float(p.b / p.n));
  }
  return img;
}

}  // namespace ml
