// Lightcuts' per-cluster error bounds (Walter et al. 2005, §4.2-4.3; §6.2 of the report):
// for a receiver x and a light-tree node C, an upper bound of the sum over the lights j in C
// of what j sends to x with visibility taken as 1:
//     sum_j lum(value_j)  <=  lum(I_C) * M * G          (visibility bound: 1)
// where I_C is the node's intensity (light_tree.h) and, for the point-VPL kernel (Eq. 8 with
// G_b = min(G, b), point_vpl.h):
//   material  M >= f_x(wo, wi) |cos wi| over the directions wi from x toward the node (its box,
//             or for directional nodes its box of directions):
//               Lambertian receivers (BSDF::is_lambertian, f = ρ/π on wo's side):
//               (ρ/π) max(0, max cos) — exact for the box's directions when the normal is
//               axis-aligned, else conservative (the box is rotated and re-boxed);
//               any other BSDF: max_f_cos(wo) — conservative (the material bound,
//               material_bounds.h), and 0 when it reflects only and the whole node lies
//               below its hemisphere.
//               Tighter, all conservative, for reflect-only glossy receivers:
//               - off the mirror: when every direction toward the node is at least
//                 kReceiverMirrorAngles[k] (2..64 degrees) off the mirror direction of wo,
//                 max_f_cos_off_mirror(wo, that angle) for the largest such k (the bound the
//                 glossy VPLs use, by reciprocity on the receiver's side);
//               - split: lambert max cos + lobe, the BSDF's Lambertian part scaled by the
//                 cosine as a Lambertian receiver's, its lobe at the same band or its peak;
//               - half vector: the lobe bounded by the smallest angle a half vector toward
//                 the node keeps from the normal (32 bands; microfacet lobes are functions
//                 of that angle, and near grazing wo it is much tighter than the angle off
//                 the mirror);
//               - grazing: when the node lies nearly in the tangent plane (max cos <= 1/2),
//                 max_f_cos_grazing(wo, c) for the smallest power of two c >= max cos, and
//                 max_f(wo) max cos (lights on the receiver's own floor are no longer bounded
//                 by the lobe's peak).
//   geometric G >= cos+(θ_y) / d^2 for oriented nodes: max over the box of the cosine to the
//               normal cone (Walter's cone test, conservative) over the squared distance to
//               the box (exact); 1 / d_min^2 for omni nodes (exact for the box); 1 for
//               directional nodes (exact).
//   spheres   nodes holding virtual spherical lights (VPL::radius > 0, kernel/vsl.h; §5.4):
//             the kernel integrates f_x cos_x f_y cos_y over the cone a sphere subtends, times
//             Φ / (π r²). Both cosine bounds above use the node's box grown by its largest
//             radius (every cone direction points at a point of some sphere), and 1/d² becomes
//             sphere_solid_angle_bound (exact for one sphere at the box's distance,
//             conservative for a node). Point lights in the same node are covered too (its
//             bound is at least 1/d²).
//   glossy    omni nodes of glossy VPLs seen from at least delta + kMirrorAngles[k]
//             (light_tree.h; 4..70 degrees) off their mirror axis use, for the largest such k,
//             the sum of each light's off-mirror intensity at the angle that leaves off its
//             own mirror direction (max_f_cos_off_mirror, material_bounds.h: microfacet D
//             bounded beyond half that angle, Phong's lobe at that angle; the peak for lights
//             more than that off the axis) — conservative; nodes whose receivers are near the
//             axis keep the peak bound. The lights' Lambertian parts are kept apart
//             (max_lambert_part) and scaled by the node's emission cosine bound, as an
//             oriented node's: the bound is
//             min(weight, lambert cos_y + lobe), the lobe at that angle or at its peak.
//             This bounds the sum over the node's lights, not the representative's estimate
//             (w_C / w_rep times its value), which can exceed it when its lobe is the
//             strongest: the error bound the cut refines by is the larger of the two
//             (cluster_error_bound).
//   sky       directional nodes whose every direction leaves the scene's box through faces
//             that geometry closes (SceneEnclosure::blocks) are blocked for the receiver:
//             bound 0 — exact, not a bound of V by 1 (the Sponza atrium's sky below the horizon).
//   clamp     for oriented nodes, also <= f_max b I_C with f_max >= f_x (ρ/π for Lambertian
//             receivers, exact; max_f for the others, conservative), so that with a
//             kernel that bounds G the bound is finite even inside the box, and Lightcuts
//             converges to bounded brute force (G_b <= b).
// Every bound is widened by a few ulps worth of slack so that float rounding in the box, cone
// and kernel arithmetic never makes it smaller than the true value (tests sample that).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "manylight/evaluate/light_tree.h"
#include "manylight/kernel/kernel.h"
#include "render/receiver.h"

namespace ml {

// Slack against float rounding (see the file comment): added to cosines, taken off squared
// distances, and a relative widening of final bounds. Shared with multidimensional_lightcuts.
inline constexpr float kCosSlack = 1e-4f;
inline constexpr float kDist2Slack = 1.f - 1e-5f;
inline constexpr float kBoundSlack = 1.f + 1e-4f;
// The angles off the mirror direction of wo at which glossy receivers bound their lobe (a
// lobe of roughness 0.1 falls ~30x by 12 degrees; a wide one needs the large angles).
inline constexpr int kReceiverMirrorBands = 6;
inline constexpr std::array<float, kReceiverMirrorBands> kReceiverMirrorAngles = {
    2.f * kPi / 180.f, 4.f * kPi / 180.f, 8.f * kPi / 180.f, 16.f * kPi / 180.f, 32.f * kPi / 180.f, 64.f * kPi / 180.f};
// Half-vector angles θ_k = 90° (k / 32)², finest near the normal (a lobe of roughness 0.1 halves
// by 4°): consecutive bands differ by at most ~1.3x in angle beyond the first few.
inline constexpr int kReceiverHalfBands = 32;
inline float widen_cos(float c) { return c <= -kCosSlack ? c : std::min(1.f, c + kCosSlack); }
// cos(max(0, θ - β)) for cos θ = c and cos β = cos_half: the largest cosine between a
// direction at angle θ from an axis and any direction of a cone of half-angle β around it
// (1 for cos_half <= -1: the cone is the sphere).
inline float widen_by_cone(float c, float cos_half) {
  if (cos_half <= -1.f) return 1.f;
  c = std::clamp(c, -1.f, 1.f);
  if (c >= cos_half) return 1.f;
  float s = std::sqrt(std::max(0.f, 1.f - c * c)), sh = std::sqrt(std::max(0.f, 1.f - cos_half * cos_half));
  return c * cos_half + s * sh;
}

// Largest dot(axis, v) / |v| over the nonzero v in the box [lo, hi] (conservative: the box is
// rotated into axis's frame and re-boxed); 1 when the box holds the origin.
float max_cos_to_box(const Vec3& axis, const Vec3& lo, const Vec3& hi);
// The same with the frame of axis already built (axis = frame.n).
float max_cos_to_box(const Frame& frame, const Vec3& lo, const Vec3& hi);
// An upper bound of Ω / (π r²) — a sphere's solid angle seen from a receiver over the area of
// its disk — for spheres of radius in [r_min, r_max] whose centres are at least sqrt(d2) away
// (r_min = 0: no cap from the radius). r_max = 0 gives 1 / d2, the point kernel's factor.
float sphere_solid_angle_bound(float d2, float r_min, float r_max);
// Squared distance from x to the box (0 inside).
float distance2_to_box(const Vec3& x, const Vec3& lo, const Vec3& hi);

// What the bounds need from a receiver, computed once per shade() call.
struct ReceiverBounds {
  Vec3 x;               // position
  Vec3 n_side;          // shading normal on the side wo is on
  Frame n_frame;        // its frame (max_cos_to_box)
  float m = 0;          // max_f_cos(wo)
  // Glossy reflect-only receivers: the mirror direction of wo (world; mirror_frame.n) and
  // in m_off[k] the bound of f |cos| at least kReceiverMirrorAngles[k] away from it (every
  // entry infinite: no off-mirror bound).
  Frame mirror_frame;
  std::array<float, kReceiverMirrorBands> m_off = array_filled<kReceiverMirrorBands>(kInfinity);
  // The same split as glossy VPLs' (max_lambert_part, max_lobe_f_cos_off_mirror):
  // f |cos| <= lambert |cos| + lobe, the lobe at its peak (lobe_peak) or at least
  // kReceiverMirrorAngles[k] off the mirror (lobe_off[k]), so that the diffuse part of a glossy
  // receiver keeps its cosine toward the node. Infinite: no split.
  float lambert = 0.f, lobe_peak = kInfinity;
  std::array<float, kReceiverMirrorBands> lobe_off = array_filled<kReceiverMirrorBands>(kInfinity);
  // The lobe by its half vector's angle (max_lobe_f_cos_half_angle): lobe_h[k] where
  // every half vector toward the node is at least θ_k (kReceiverHalfBands) from the normal, from
  // cos θ_h = (cos_o + cos_i) / sqrt(2 + 2 wo·wi) with cos_i at most max cos toward the node
  // and wo·wi at least -max cos to -wo (wo_neg_frame). Infinite: none (no lobe bound is finer
  // than its peak).
  std::array<float, kReceiverHalfBands> lobe_h = array_filled<kReceiverHalfBands>(kInfinity);
  Frame wo_neg_frame;
  float cos_o = 0.f;
  // Non-Lambertian reflect-only receivers: max_f_cos_grazing(wo, 2^-(k+1)) in m_grazing[k],
  // for nodes whose every direction has cos <= 2^-(k+1) (material_bound; infinite: none).
  static constexpr int kGrazingBands = 8;
  std::array<float, kGrazingBands> m_grazing = array_filled<kGrazingBands>(kInfinity);
  float f_max = kInfinity;  // >= f(wo, wi) for every wi (max_f; ρ/π when Lambertian)
  bool lambertian = false;
  bool reflect_only = true;
  uint32_t max_vpl_depth = ~0u;
  float g_bound = kInfinity;  // the kernel's b (infinite: G unbounded)
  bool spheres = false;       // the kernel is VSLKernel: nodes' radii are spheres
  // The scene's closed bounding-box faces: directional nodes whose every direction they stop
  // send exactly nothing (enclosure.h), so the bound is 0 there. Null: not used.
  const SceneEnclosure* enclosure = nullptr;
  SceneEnclosure::View sky;  // enclosure's view of x
};
// grazing_bounds = false leaves glossy receivers without the grazing bands and f_max (Stochastic
// Lightcuts: its cut must keep refining the receiver's own floor, stochastic_lightcuts.cpp).
ReceiverBounds make_receiver_bounds(const Receiver& r, float g_bound, bool grazing_bounds = true);
// For `kernel`: its G bound, and spheres when it is the VSL kernel (VPL::radius is then read
// from the tree; with any other kernel radii are ignored: point bounds).
ReceiverBounds make_receiver_bounds(const Receiver& r, const VPLKernel& kernel, bool grazing_bounds = true);
// The same, with the scene's enclosure (what the evaluators use).
ReceiverBounds make_receiver_bounds(const Scene& scene, const Receiver& r, const VPLKernel& kernel,
                                    bool grazing_bounds = true);
// The kernel's bound b on G when it is the point-VPL kernel; infinite otherwise.
float kernel_g_bound(const VPLKernel& kernel);

struct MaterialBound {
  float f_cos = 0;           // >= f |cos| toward the node
  float f_max = kInfinity;   // >= f itself (finite for Lambertian receivers only)
};
MaterialBound material_bound(const ReceiverBounds& rb, const LightTree& tree, uint32_t node);
// The half-vector band (ReceiverBounds::lobe_h) for directions wi with cos wi <= cos_i_max and
// wo·wi >= wo_wi_min, seen from wo with cos wo = cos_o: every half vector normalize(wo + wi)
// is then at least that band's θ_k (kReceiverHalfBands) from the normal, since
// cos θ_h = (cos_o + cos_i) / sqrt(2 + 2 wo·wi).
size_t receiver_half_band(float cos_o, float cos_i_max, float wo_wi_min);
// G of the file comment. min_d2 > 0 replaces distances below sqrt(min_d2) (importance only).
// `spheres`: use the node's radii (virtual spherical lights).
// cos_out, when given, receives the emission cosine bound toward x (1 for directional nodes
// and nodes without a cone); omni nodes cull with it here, and glossy ones scale their
// Lambertian part by it (cluster_bound).
float geometric_bound(const LightTree& tree, uint32_t node, const Vec3& x, float min_d2 = 0.f, bool spheres = false,
                      float* cos_out = nullptr);

// The node's weight, or for omni nodes of glossy VPLs the smaller split bound (the file
// comment's "glossy") toward receivers whose directions from the node's lights all lie in the
// box [dir_lo, dir_hi]; cos_y: the node's emission cosine bound toward them (1 without a cone).
// cluster_bound uses it for one receiver, multidimensional Lightcuts for a gather cluster.
float glossy_node_weight(const LightTree& tree, uint32_t node, const Vec3& dir_lo, const Vec3& dir_hi, float cos_y);
// glossy_node_weight toward receiver x (the lights' box grown by the sphere radius, `spheres`).
float glossy_weight(const LightTree& tree, uint32_t node, const Vec3& x, bool spheres, float cos_y);

// Whether node is a directional node the receiver's enclosure blocks whole (the file comment's
// "sky"): exactly zero, not a bound.
inline bool sky_blocked(const ReceiverBounds& rb, const LightTree& tree, uint32_t node) {
  return rb.enclosure && tree.kind(node) == LightTreeKind::Directional &&
         rb.enclosure->blocks(rb.sky, tree.lo(node), tree.hi(node));
}

// lum(I_C) M G with the clamp: the bound on the luminance the node can send to the receiver.
// 0 when the node is black, beyond the receiver's max_vpl_depth, or entirely behind it.
float cluster_bound(const ReceiverBounds& rb, const LightTree& tree, uint32_t node);

// The error bound of a cluster (§6.2: refine while it exceeds the threshold) whose true value
// is at most `bound` and whose estimate, the representative's value times w_C / w_rep, has
// luminance `estimate`: both are non-negative and at most the larger of the two, so their
// difference is too. The estimate can exceed `bound`: the glossy split (glossy_node_weight)
// sums each light's own lobe, and a representative with the strongest lobe, scaled by the
// cluster's whole intensity, overshoots that sum.
inline float cluster_error_bound(float bound, float estimate) { return std::max(bound, estimate); }
// The same with the distance clamped to at least half the node's diagonal: finite where the
// receiver is inside the box, so it can weight a stochastic choice (Stochastic Lightcuts).
// Zero exactly where cluster_bound is zero.
float cluster_importance(const ReceiverBounds& rb, const LightTree& tree, uint32_t node);

}  // namespace ml
