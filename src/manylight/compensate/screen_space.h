// Approximate screen-space bias compensation (Novák, Engelhardt, Dachsbacher 2011; §5.2 of the
// report). Bounding G to G_b = min(G, b) (§5) removes the residual transport T_r, whose
// geometry term is G_r = max(G - b, 0). With the bounded solution B = T Le + T_b L̂ known at
// every point seen by the camera, the full solution is (§5.2)
//
//   L ≈ Le + sum_{i>=0} T_r^i B,
//
// so the missing energy is C = T_r B + T_r^2 B + ... . This pass stores B in screen space
// (one ScreenPoint per pixel: position, normal oriented toward the camera, the world-space area
// the pixel's sample stands for, and its source radiance) and applies T_r `iterations` times:
//
//   C_i(x) = sum_y f_x(wo_x, x->y) G_r(x, y) C_{i-1}(y) A_y,   C_0 = source,
//
// over the other pixels y, and returns C_1 + ... + C_iterations per pixel. Each term is Eq. 9
// with the integral over surfaces replaced by a sum over the surfaces the pixels see; G there
// is the point-to-disk form cos_x cos_y / (d^2 + A_y / pi), since a pixel stands for a patch,
// and for pixels closer than a few footprints the exact integral of cos_x cos_y / d^2 over the
// pixel's footprint parallelogram (clipped to x's hemisphere; Lambert's polygon formula, as in
// radiosity form factors): near an edge where two surfaces meet, the pixels next to x carry
// most of the residual, which a one-point rule gets badly wrong (jittered samples nearly
// touching give G A >> 1: splotches) and a disk rule underestimates.
//
// Hierarchy: a quadtree over the screen (a 2x2 mip pyramid of pixel groups) holds each group's
// world-space bounding box, area, area-weighted centroid, normal and radiance. A group whose
// box is farther than 1/sqrt(b) from x is skipped whole (G <= 1/d^2 <= b there, so G_r = 0:
// this is the radius cut-off of the residual); a group small against its distance
// (extent < open_ratio * distance) with coherent normals is gathered as one point; the rest
// is opened down to single pixels. G_r is not linear in G (it is cut at b), so a group near
// the cut-off radius gathered as one point is wrong by how much G varies over it: open_ratio
// 0.15 keeps that within ~3% on an open corner (0.5: ~8% too little; tests/
// test_singularity_local.cpp, GatherMatchesTheResidualOfAnOpenCorner).
//
// What it misses or approximates (the drawbacks the report names):
//   - surfaces off screen or hidden behind others send nothing: their residual light is lost;
//   - no visibility between x and y (as in the paper: G_r is short-range, so occlusion between
//     close points is rare); light can leak through thin occluders closer than 1/sqrt(b);
//   - y is assumed Lambertian: the radiance it sends toward x is the one it sends toward the
//     camera (wrong for glossy y);
//   - surfaces seen at grazing angles are undersampled by the pixels: a pixel's area
//     A = omega d^2 / |cos| is computed with |cos| clamped to at least min_cos, so such
//     surfaces send too little (and a pixel never stands for an unbounded area);
//   - the pixel sum is a midpoint rule for a kernel that is large near edges where surfaces
//     meet: a single screen sample of each pixel, not an integral over the pixel's footprint.
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include "render/receiver.h"
#include "manylight/compensate/compensation.h"
#include <memory>

namespace ml {

// f_x(wo, w) and |cos θ_x| for light from world direction w at receiver r (the Lambertian
// fast path of prepare_receiver when it applies).
inline RGB receiver_f(const Receiver& r, const Vec3& w, float& cos_x) {
  Vec3 wi = r.si.to_local(w);
  cos_x = std::abs(wi.z);
  return receiver_f(r, wi);
}

struct ScreenPoint {
  Vec3 p;                // world position
  Vec3 n;                // shading normal, on the side the camera sees
  float area = 0.f;      // world-space area the sample stands for; 0: not a source
  RGB source;            // C_0: radiance leaving toward the camera (Lambertian: in every direction)
  // The pixel's footprint on the tangent plane: the parallelogram p +- e1/2 +- e2/2 of area
  // |e1 x e2| = area. Zero: a disk of that area (point-to-disk geometry term).
  Vec3 e1, e2;
};

struct ScreenSpaceOptions {
  float g_bound = 0.f;        // b; infinite: nothing to compensate
  int iterations = 2;         // terms of the T_r series
  float open_ratio = 0.15f;   // a group is gathered whole when its extent < open_ratio * distance
};

struct ScreenSpaceCounts {
  uint64_t pair_evals = 0;     // pixel-to-pixel terms
  uint64_t group_evals = 0;    // whole groups gathered as one point
};

// The world-space area a pixel's sample at `p` (normal `ng`, camera at `eye`) stands for:
// omega d^2 / max(|cos|, min_cos), omega the pixel's solid angle.
float screen_pixel_area(const Vec3& eye, const Vec3& p, const Vec3& ng, float omega, float min_cos = 0.1f);

// receivers[k] (null: pixel k has no receiver) and points[k] for the w x h pixels in row-major
// order. Returns the compensation C_1 + ... + C_iterations leaving each receiver toward its
// viewer (multiply by the camera path's throughput). Deterministic; parallel over rows.
std::vector<RGB> screen_space_compensation(const std::vector<const Receiver*>& receivers,
                                           const std::vector<ScreenPoint>& points, int w, int h,
                                           const ScreenSpaceOptions& o, ScreenSpaceCounts& counts);

// The compensation row `screen-space`: ss_iterations.
std::unique_ptr<Compensation> create_screen_space_compensation(const ParamSet& params);
std::vector<StageParam> screen_space_params();

}  // namespace ml
