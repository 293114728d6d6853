// Image statistics and comparison (DESIGN.md, "Correctness habits"): relative MSE as the
// rendering literature uses it, mean over pixels and channels of (a - r)^2 / (r^2 + eps) with
// eps = 0.01 (the offset keeps dark reference pixels from dominating), plus RMSE, MAE and a
// false-colour map of the per-pixel relative squared error.
#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/image.h"

namespace ml {

namespace {

constexpr double kRelEpsilon = 0.01;

// Relative squared error of one channel value against its reference. A non-finite test value
// (NaN or inf, the usual symptom of a 0/0 in a pdf) counts as an error of exactly 1: that is the
// limit a black pixel reaches against a bright reference, so a renderer cannot hide NaNs by
// improving the comparison, and one NaN pixel stays visible in the mean without making the
// whole result NaN (which would tell nothing about the rest of the image).
double rel_sq_error(float a, float r) {
  if (!std::isfinite(a)) return 1.0;
  const double d = double(a) - double(r);
  return d * d / (double(r) * double(r) + kRelEpsilon);
}

// Blue -> green -> yellow -> red, evenly spaced in t in [0, 1].
RGB ramp(double t) {
  static const RGB stops[4] = {RGB(0, 0, 1), RGB(0, 1, 0), RGB(1, 1, 0), RGB(1, 0, 0)};
  t = std::clamp(t, 0.0, 1.0) * 3.0;
  const int i = std::min(int(t), 2);
  const float f = float(t - i);
  return stops[i] * (1.f - f) + stops[i + 1] * f;
}

void check_same_size(const Image& img, const Image& ref) {
  if (img.width != ref.width || img.height != ref.height)
    fail("image sizes differ: {} x {} against reference {} x {}", img.width, img.height, ref.width, ref.height);
  if (img.pixels.empty()) fail("cannot compare empty images");
}

}  // namespace

RGB Image::mean() const {
  if (pixels.empty()) return RGB(0.f);
  // Doubles: a float sum of a 4k image loses the last digits the comparisons look at.
  double s[3] = {0, 0, 0};
  for (const RGB& p : pixels)
    for (int c = 0; c < 3; ++c) s[c] += p[c];
  const double n = double(pixels.size());
  return RGB(float(s[0] / n), float(s[1] / n), float(s[2] / n));
}

namespace {

ImageErrors compare_impl(const Image& img, const Image& ref, const Image* mask, int channel) {
  check_same_size(img, ref);
  if (mask) check_same_size(*mask, ref);
  double rel = 0, sq = 0, abs_sum = 0;
  size_t pixels = 0, nonfinite = 0;
  for (int y = 0; y < ref.height; ++y) {
    for (int x = 0; x < ref.width; ++x) {
      if (mask && !(mask->at(x, y)[channel] > 0.5f)) continue;
      ++pixels;
      const RGB& a = img.at(x, y);
      const RGB& r = ref.at(x, y);
      if (!std::isfinite(a.r) || !std::isfinite(a.g) || !std::isfinite(a.b)) ++nonfinite;
      for (int c = 0; c < 3; ++c) {
        if (!std::isfinite(r[c])) fail("reference image has a non-finite value at pixel ({}, {})", x, y);
        rel += rel_sq_error(a[c], r[c]);
        // For RMSE and MAE a non-finite test value is scored as black (a = 0): a finite penalty
        // that still counts the pixel as wrong by the whole reference value.
        const double d = std::isfinite(a[c]) ? double(a[c]) - double(r[c]) : -double(r[c]);
        sq += d * d;
        abs_sum += std::abs(d);
      }
    }
  }
  ImageErrors e;
  e.pixels = pixels;
  e.nonfinite_pixels = nonfinite;
  if (pixels == 0) return e;
  const double n = 3.0 * double(pixels);
  e.rel_mse = rel / n;
  e.rmse = std::sqrt(sq / n);
  e.mae = abs_sum / n;
  return e;
}

}  // namespace

ImageErrors compare_images(const Image& img, const Image& ref) { return compare_impl(img, ref, nullptr, 0); }

ImageErrors compare_images_masked(const Image& img, const Image& ref, const Image& mask, int channel) {
  if (channel < 0 || channel > 2) fail("mask channel {} must be 0, 1 or 2", channel);
  return compare_impl(img, ref, &mask, channel);
}

Image relative_error_image(const Image& img, const Image& ref) {
  check_same_size(img, ref);
  Image out(ref.width, ref.height);
  for (size_t i = 0; i < ref.pixels.size(); ++i) {
    const RGB& a = img.pixels[i];
    const RGB& r = ref.pixels[i];
    // Non-finite values in either image are flagged magenta, outside the ramp's colours, so
    // they stand out instead of reading as "large error".
    if (!a.is_finite() || !r.is_finite()) {
      out.pixels[i] = RGB(1, 0, 1);
      continue;
    }
    const double e = (rel_sq_error(a.r, r.r) + rel_sq_error(a.g, r.g) + rel_sq_error(a.b, r.b)) / 3.0;
    // log10 of the error from 1e-5 (blue; below a converged render's noise) to 1 (red; the
    // error of a black pixel against a bright one), the range where relMSE values live.
    const double t = e > 0 ? (std::log10(e) + 5.0) / 5.0 : 0.0;
    out.pixels[i] = ramp(t);
  }
  return out;
}

}  // namespace ml
