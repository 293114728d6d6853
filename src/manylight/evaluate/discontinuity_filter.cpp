#include "manylight/evaluate/discontinuity_filter.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"

namespace ml {

bool same_surface(const FilterSample& p, const FilterSample& q, const DiscontinuityFilterOptions& o) {
  if (!p.valid || !q.valid) return false;
  if (p.material != q.material) return false;  // glossy against anything else
  if (std::abs(q.depth - p.depth) > o.depth_tolerance * p.depth) return false;
  return dot(p.normal, q.normal) >= o.normal_cosine;
}

std::vector<RGB> discontinuity_filter(const std::vector<RGB>& values, const std::vector<FilterSample>& g, int w, int h,
                                      const DiscontinuityFilterOptions& o) {
  if (o.n <= 1) return values;
  std::vector<RGB> out(values.size());
  // A window centred on the pixel that holds each residue mod n with total weight 1: n
  // pixels for odd n; for even n, n + 1 pixels with the two ends at weight 1/2 (the same
  // residue). An off-centre box of n pixels would shift the image by half a pixel: a bias
  // proportional to the gradient of the light. At a border the window moves inward.
  const int n = o.n, half = n / 2, size = n % 2 ? n : n + 1;
  const auto tap_weight = [&](int i) { return n % 2 == 0 && (i == 0 || i == size - 1) ? 0.5 : 1.0; };
  const auto window_start = [&](int x, int extent) { return std::clamp(x - half, 0, std::max(0, extent - size)); };
  parallel_for(size_t(h), 1, [&](size_t y0, size_t y1) {
    for (int y = int(y0); y < int(y1); ++y)
      for (int x = 0; x < w; ++x) {
        const size_t p = size_t(y) * size_t(w) + size_t(x);
        if (!g[p].valid) {
          out[p] = values[p];
          continue;
        }
        double sum[3] = {0, 0, 0}, weight[3] = {0, 0, 0};
        const int wx = window_start(x, w), wy = window_start(y, h);
        for (int j = 0; j < size && wy + j < h; ++j)
          for (int i = 0; i < size && wx + i < w; ++i) {
            const size_t q = size_t(wy + j) * size_t(w) + size_t(wx + i);
            if (q != p && !same_surface(g[p], g[q], o)) continue;
            const double wq = tap_weight(i) * tap_weight(j);
            for (int c = 0; c < 3; ++c)
              if (g[q].reflectance[c] > 0.f) {
                sum[c] += wq * double(values[q][c]) / double(g[q].reflectance[c]);
                weight[c] += wq;
              }
          }
        RGB v = values[p];
        for (int c = 0; c < 3; ++c)
          if (weight[c] > 0) v[c] = float(double(g[p].reflectance[c]) * sum[c] / weight[c]);
        out[p] = v;
      }
  });
  return out;
}

}  // namespace ml
