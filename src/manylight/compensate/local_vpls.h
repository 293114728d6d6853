// Bias compensation with local VPLs (Davidovič, Křivánek, Hašan, Slusallek, Bala 2010; §5.3 of
// the report). The bounded global VPLs (traced from the lights, G_b = min(G, b)) keep the
// long-range transport; the residual short-range part T_r, with G_r = max(G - b, 0), is handled
// by "local" VPLs traced from the camera, each lighting only the tile of pixels it came from,
// with no visibility test.
//
// What is implemented, per tile of `tile` x `tile` pixels and per camera sample index:
//   1. `local_vpls` times: pick a pixel x0 of the tile uniformly among those with a receiver,
//      sample its BSDF (non-delta lobes; a delta sample makes no local VPL but still counts
//      as one of the `local_vpls` tries), trace one bounce to the first hit y.
//   2. At y, the light leaving toward x0 is estimated by the caller's `source`: the bounded
//      global solution B(y) = T Le + T_b L̂ (direct light by NEE + global VPLs), plus Le(y) when
//      direct light itself goes through bounded VPLs (direct=vpl: then T_r also acts on Le).
//   3. The local VPL lights every pixel x of the tile with
//        f_x(wo_x, x->y) G_r(x, y) L_y / (local_vpls * p(y)),
//      p(y) the area density of y under step 1: the mixture (1/M) sum_{x_j in tile}
//      pdf_j(x_j -> y) |cos θ_y| / d(x_j, y)^2 over the tile's M receivers. Since every x is
//      one of the x_j, p(y) covers x's own BSDF sampling, and G_r / p stays bounded as y -> x
//      (the 1/d^2 of G cancels against x's own term): no splotches.
// The sum of the global (bounded) and local parts then estimates T_b L̂ + T_r B, i.e. the
// full solution to first order in T_r, without bias where its assumptions hold.
//
// Approximations (what it misses):
//   - no visibility between the tile's pixels and y, and p(y) counts every x_j as seeing y:
//     where y is occluded from some pixels (behind a corner of the tile) the compensation is
//     too low for them and present where it should be shadowed (the paper's assumption: the
//     global part carries the indirect shadows, the local one only short-range transport);
//   - y is treated as Lambertian: the light it sends toward x0 is used for every pixel of the
//     tile on the same side of y; y with only delta lobes (mirrors, glass) makes no local VPL;
//   - one compensation bounce: local VPLs are lit by the bounded global solution only, so
//     T_r^2 B and higher terms (inter-reflections inside deep creases) are missing;
//   - each tile has its own local VPLs: with few per pixel the compensation's noise shows as
//     tile-sized blocks (the paper's tiles share their lights' noise the same way).
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "core/sampler.h"
#include "render/receiver.h"
#include "render/stats.h"
#include "scene/scene.h"
#include "manylight/compensate/compensation.h"
#include <memory>

namespace ml {

struct LocalVplOptions {
  float g_bound = 0.f;  // b; infinite: nothing to compensate
  int tile = 8;         // tile edge in pixels
  int local_vpls = 64;  // camera paths (local VPL tries) per tile
};

struct LocalVplCounts {
  uint64_t local_vpls = 0;     // local VPLs made (hits with light leaving them)
  uint64_t contributions = 0;  // (local VPL, pixel) pairs with G > b
};

// Radiance leaving si toward world direction wo (the bounded global solution there).
using LocalSourceFn = std::function<RGB(const SurfaceInteraction& si, const Vec3& wo, Sampler& sampler,
                                        LocalCounts& counts)>;

// receivers[k] (null: pixel k has no receiver) for the w x h pixels in row-major order.
// Returns the compensation leaving each receiver toward its viewer (multiply by the camera
// path's throughput). Deterministic: the randomness of tile t depends only on (seed, t).
std::vector<RGB> local_vpl_compensation(const Scene& scene, const std::vector<const Receiver*>& receivers, int w,
                                        int h, const LocalVplOptions& o, uint64_t seed, const LocalSourceFn& source,
                                        LocalVplCounts& counts, RenderStats& stats);

// The compensation row `local`: local_tile, local_vpls.
std::unique_ptr<Compensation> create_local_vpl_compensation(const ParamSet& params);
std::vector<StageParam> local_vpl_params();

}  // namespace ml
