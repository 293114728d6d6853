// The geometry-aware filter of interleaved sampling (§7.2 of the report; the discontinuity
// buffer of Keller & Heidrich 2001, as Wald et al. 2002 use it for instant radiosity): every
// pixel of an n x n tile was shaded with another of n^2 VPL subsets; the filter averages, per
// pixel, the window centred on it that holds each subset with weight 1 (n x n pixels for odd
// n; (n + 1)^2 with half-weight ends for even n), over the neighbours that
// see the same surface: a relative depth difference below `depth_tolerance` and normals with a
// cosine above `normal_cosine`. Values are divided by each receiver's reflectance before the
// average and multiplied by the pixel's own after it (what is smooth is the incident light,
// not the texture); a glossy receiver averages only with receivers of the same material.
#pragma once
#include <cstdint>
#include <vector>

#include "core/color.h"
#include "core/vec.h"

namespace ml {

// One pixel's G-buffer entry for the filter.
struct FilterSample {
  bool valid = false;       // the pixel has a receiver
  float depth = 0.f;        // distance from the camera ray's origin
  Vec3 normal;              // shading normal, facing the viewer
  RGB reflectance;          // per channel; 0 in a channel: no information there
  const void* material = nullptr;  // glossy receivers: which material (null: Lambertian)
};

struct DiscontinuityFilterOptions {
  int n = 4;                    // tile side: n^2 subsets
  float depth_tolerance = 0.1f; // |d_q - d_p| <= tolerance x d_p
  float normal_cosine = 0.9f;   // dot(n_p, n_q) >= this
};

// Whether q may be averaged into p.
bool same_surface(const FilterSample& p, const FilterSample& q, const DiscontinuityFilterOptions& o);

// values: the interleaved shading of w x h pixels (row-major). Returns the filtered image;
// with n = 1 it returns `values` unchanged. Invalid pixels stay as they are. Deterministic;
// parallel over rows.
std::vector<RGB> discontinuity_filter(const std::vector<RGB>& values, const std::vector<FilterSample>& gbuffer, int w,
                                      int h, const DiscontinuityFilterOptions& o);

}  // namespace ml
