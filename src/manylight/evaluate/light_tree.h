// The light tree of Lightcuts (Walter et al. 2005, "Lightcuts: a scalable approach to
// illumination", §4.1; §6.1-6.2 of the report) over one VPL set.
//
// Every VPL becomes one light of one of three kinds, and each kind gets its own binary tree
// (Walter et al. §4.1: a cluster holds lights of one type, so that one bound fits them all):
//   Oriented     Surface VPLs on Lambertian surfaces and Oriented VPLs (area-light samples):
//                a cosine lobe around an emission normal; nodes bound the normals by a cone.
//   Omni         LightRef point and spot lights, and Surface VPLs on non-Lambertian surfaces
//                (their lobe f_y cos_y has no cosine we can factor out, so it is bounded as a
//                whole by max_f_cos, material_bounds.h). Those on reflect-only BSDFs light
//                only the half-space their incident side faces: their nodes keep a normal cone
//                too, used to cull (not to scale) the bound; any point light in a node makes
//                its cone the sphere.
//   Directional  Directional VPLs (environment) and LightRef directional lights: a bounding box
//                of unit directions toward the light instead of a position.
//
// The "intensity" I_j of light j is the RGB factor its kernel value is bounded by, once the
// receiver's material term (f_x cos_x) and the geometric term are taken out (lightcut_bounds.h):
//   Oriented  Lambertian Surface VPL (BSDF::is_lambertian): Φ f_y (exact); Oriented VPL: (1/pdf) Le (exact: our area
//             lights emit the same radiance in every direction of their front side);
//   Omni      point/spot: the peak radiant intensity; non-Lambertian Surface VPL: Φ max_f_cos
//             at the incident direction (a bound of f_y cos_y by reciprocity of the VPL's BSDF);
//   Directional  the irradiance.
// A node's intensity is the sum over its lights; its scalar weight is the luminance of that.
//
// Build (what we do instead of Walter's greedy bottom-up pairing, to stay O(n log n) and
// parallel): top-down. At each node the lights' keys — position, plus c times the normal for
// oriented lights or the mirror direction for glossy omni lights (c = the diagonal of the
// lights' bounding box, Walter's scaling) — are binned (16 bins) along each axis of their 3D
// or 6D bounding box, and the axis and split minimising the sum over both sides of the
// Lightcuts metric  I (diag^2 + c^2 (1 - cos half-angle)^2)  are taken (the cone is estimated
// from the box of directions for this). Trying every axis instead of the widest costs twice
// the build time and saves a few per cent of the cut; mirror keys save more on glossy scenes,
// because narrow mirror cones get off-mirror bounds (bench/RESULTS.md). Degenerate keys split in half;
// below depth 48 an object median guarantees O(log n) depth. Subtrees of >= 4096 lights are
// built in parallel. Bounds are then computed bottom-up: box = union of child boxes, cone =
// union of child cones (pbrt-v4's DirectionCone::Union, widened by a few ulps so that rounding
// never makes it too small), intensity = sum. Each node's representative is its left or
// right child's, picked with probability proportional to their weights from a hash of (seed,
// node), so P(rep = j) = w_j / w_node (by induction) and the build is deterministic.
//
// Layout: one 64-byte record per node (Node), node i's left child is i + 1 and its right child
// i + 2 m_left for a left subtree of m_left lights, so a subtree of m lights takes exactly
// 2m - 1 consecutive nodes and parallel subtrees never share an index. A node also names the
// representative of its child that does not share its own (rep_other): refining it evaluates
// that one light anew, and Lightcuts can start loading its kernel data together with the two
// children instead of after them.
#pragma once
#include <array>
#include <span>
#include <cstdint>
#include <string>
#include <vector>

#include "core/color.h"
#include "core/vec.h"
#include "manylight/vpl.h"
#include "scene/scene.h"

namespace ml {

enum class LightTreeKind : uint8_t { Omni = 0, Oriented = 1, Directional = 2 };

// Glossy VPLs (Omni Surface VPLs) send most of their light near the mirror direction of the
// incident light; beyond each of these angles from it their lobe is bounded by the smaller
// max_f_cos_off_mirror (material_bounds.h; lightcut_bounds.h uses the largest angle a
// receiver is off by).
inline constexpr int kMirrorLevels = 8;
inline constexpr std::array<float, kMirrorLevels> kMirrorAngles = {
    4.f * kPi / 180.f,  8.f * kPi / 180.f,  12.f * kPi / 180.f, 17.f * kPi / 180.f,
    25.f * kPi / 180.f, 35.f * kPi / 180.f, 50.f * kPi / 180.f, 70.f * kPi / 180.f};
inline constexpr int kLightTreeKinds = 3;
// An array of N floats, every entry v (bounds default to infinite, limits to "never").
template <size_t N>
constexpr std::array<float, N> array_filled(float v) {
  std::array<float, N> a{};
  a.fill(v);
  return a;
}
const char* to_string(LightTreeKind k);

// One VPL as the tree sees it.
struct TreeLight {
  Vec3 p;           // position; Directional: unit direction from receivers toward the light
  Vec3 n;           // Oriented, and Omni with `hemisphere`: the emission-side normal (unit)
  RGB intensity;    // see the file comment
  uint32_t vpl = 0; // index in the VPLSet
  uint32_t depth = 0;
  float radius = 0;  // virtual spherical light radius (Surface VPLs, §5.4); 0: a point
  // Omni lights that send nothing below the plane of n: Surface VPLs on reflect-only,
  // non-Lambertian BSDFs (f_y(wo, wi) = 0 when wo and wi are on opposite sides).
  bool hemisphere = false;
  // Omni Surface VPLs: the mirror direction of the incident light (unit, world) and the split
  // of their intensity bound (max_lambert_part, max_lobe_f_cos_off_mirror in
  // material_bounds.h), as luminances: toward a direction of emission cosine cos_y at least
  // kMirrorAngles[k] off the mirror, f_y cos_y <= lambert cos_y + lobe_off[k] (lobe_peak at
  // any angle).
  bool has_mirror = false;
  Vec3 mirror;
  float lambert = 0.f, lobe_peak = kInfinity;  // unset lobes bound nothing (min with the weight)
  std::array<float, kMirrorLevels> lobe_off = array_filled<kMirrorLevels>(kInfinity);
  LightTreeKind kind = LightTreeKind::Omni;
};

// Classifies one VPL and computes its intensity. Throws ml::Error for a LightRef to a light
// that is not a delta light, or an index out of range.
// `radius`: the kernel's sphere radius for the VPL (virtual spherical lights; 0: a point).
TreeLight classify_vpl(const Scene& scene, const VPL& vpl, uint32_t index, float radius = 0.f);

struct LightTreeStats {
  size_t lights = 0, nodes = 0, bytes = 0;
  std::array<size_t, kLightTreeKinds> lights_per_kind{};
  double build_seconds = 0;
  double bytes_per_light() const { return lights ? double(bytes) / double(lights) : 0.0; }
  std::string to_string() const;
};

// What building and holding a tree costs per light, at most: the classified lights of the
// build and about two nodes per light (bytes_per_light() reports the held part, ~164 bytes).
inline constexpr double kLightTreeBytesPerLight = double(sizeof(TreeLight)) + 2.0 * 170.0;

class LightTree {
 public:
  static constexpr uint32_t kNone = ~0u;

  // Builds the three trees over every VPL of `vpls` (leaves = all lights). `radii`: the
  // kernel's sphere radius per VPL (VPLKernel::bounds(); empty: every light a point).
  void build(const Scene& scene, const VPLSet& vpls, uint64_t seed, std::span<const float> radii = {});
  // The same from already classified lights (tests and other evaluators).
  void build(std::vector<TreeLight> lights, uint64_t seed);
  // Whether glossy omni lights split by their mirror directions too (6D keys; on by default).
  // Lightcuts gains from it (narrow mirror cones get off-mirror bounds); Stochastic Lightcuts
  // loses, because its importance within spatially looser clusters is worse, so it turns them
  // off (both measured in bench/RESULTS.md, "Figures from source comments").
  void set_split_by_mirror(bool on) { split_by_mirror_ = on; }

  // Root of the tree of kind k, or kNone when no light has that kind.
  uint32_t root(LightTreeKind k) const { return roots_[size_t(k)]; }
  size_t node_count() const { return nodes_.size(); }
  size_t light_count() const { return light_count_; }

  bool is_leaf(uint32_t i) const { return nodes_[i].leaf != 0; }
  // One past the last node of i's subtree: the subtree is the index range [i, subtree_end(i)).
  uint32_t subtree_end(uint32_t i) const { return end_[i]; }
  uint32_t left(uint32_t i) const { return nodes_[i].leaf ? kNone : i + 1; }
  // Starts loading node i (and its mirror cone): cuts refine in no useful memory order, so
  // they issue a node pair's misses together.
  void prefetch(uint32_t i) const {
    __builtin_prefetch(&nodes_[i]);
    if (i < mirror_.size()) __builtin_prefetch(&mirror_[i]);
  }
  uint32_t right(uint32_t i) const { return nodes_[i].right; }
  // VPL index of the representative (for a leaf: its one light).
  uint32_t rep(uint32_t i) const { return nodes_[i].rep; }
  // The representative of the child that does not share rep(i) (kNone for a leaf): refining
  // i evaluates only this light anew, and the node says which before its children load.
  uint32_t rep_other(uint32_t i) const { return nodes_[i].rep_other; }
  // light_weight(rep(i)), kept in the node: no second memory access on the hot path.
  float rep_weight(uint32_t i) const { return nodes_[i].rep_weight; }
  LightTreeKind kind(uint32_t i) const { return LightTreeKind(nodes_[i].kind); }
  const Vec3& lo(uint32_t i) const { return nodes_[i].lo; }
  const Vec3& hi(uint32_t i) const { return nodes_[i].hi; }
  // Normal cone (Oriented nodes): every light's normal is within acos(cos_half) of axis.
  const Vec3& axis(uint32_t i) const { return nodes_[i].axis; }
  float cos_half(uint32_t i) const { return nodes_[i].cos_half; }
  const RGB& intensity(uint32_t i) const { return intensity_[i]; }
  float weight(uint32_t i) const { return nodes_[i].weight; }
  // Smallest light-path depth below the node, saturated at 255 (lets a receiver cull whole
  // subtrees beyond its max_vpl_depth).
  uint32_t min_depth(uint32_t i) const { return nodes_[i].min_depth; }
  // Smallest and largest virtual-spherical-light radius below the node (VPL::radius; 0 for
  // point lights): the sphere bounds of lightcut_bounds.h. Stored only when some light has one.
  float radius_min(uint32_t i) const { return rmin_.empty() ? 0.f : rmin_[i]; }
  float radius_max(uint32_t i) const { return rmax_.empty() ? 0.f : rmax_[i]; }
  bool has_radii() const { return !rmax_.empty(); }
  // Omni nodes of glossy VPLs: a cone holding every light's mirror direction (cos_half -1:
  // none, e.g. a point light is below) and the sums of their lights' split intensities
  // (TreeLight::lambert, lobe_peak, lobe_off). Stored only when some light has a mirror
  // direction. cos_limit[k]: the cosine of delta + kMirrorAngles[k], delta a deviation off
  // the axis that most of the lights' lobes lie within (the half-angle at a leaf), or -2 where
  // that angle reaches pi or there is no cone; receivers at least that far off the axis get
  // lobe_off[k], each light's lobe bound at what that angle leaves of its own deviation
  // (light_tree.cpp, axis_relative_lobes). Point lights below add their whole weight to
  // lobe_peak and lobe_off.
  struct MirrorCone {
    Vec3 axis;
    float cos_half = -1.f;
    std::array<float, kMirrorLevels> lobe_off = array_filled<kMirrorLevels>(kInfinity);
    std::array<float, kMirrorLevels> cos_limit = array_filled<kMirrorLevels>(-2.f);
    float lambert = 0.f, lobe_peak = kInfinity;
  };
  bool has_mirror_cones() const { return !mirror_.empty(); }
  // Omni nodes only (i < the omni tree's node count).
  const MirrorCone& mirror_cone(uint32_t i) const { return mirror_[i]; }
  // Scalar weight of VPL j's own light (what its representative share is measured against).
  float light_weight(uint32_t vpl) const { return light_weight_[vpl]; }

  const LightTreeStats& stats() const { return stats_; }
  // The Lightcuts size metric of node i: w (diag^2 + c^2 (1 - cos)^2).
  float metric(uint32_t i) const;
  float direction_scale() const { return c_; }

 private:
  struct Builder;
  friend struct Builder;
  void resize(size_t nodes);

  std::array<uint32_t, kLightTreeKinds> roots_{kNone, kNone, kNone};
  bool split_by_mirror_ = true;
  size_t light_count_ = 0;
  float c_ = 0;
  // What a cut visits, in one cache line per node (Lightcuts touches nodes in no useful
  // order: one line per node instead of one per field). A node's left child is i + 1.
  struct alignas(64) Node {
    Vec3 lo;
    float weight = 0;
    Vec3 hi;
    float cos_half = 0;
    Vec3 axis;
    uint32_t rep = 0;
    uint32_t right = kNone;
    float rep_weight = 0;
    uint8_t kind = 0, min_depth = 0, leaf = 1;
    uint32_t rep_other = kNone;
  };
  static_assert(sizeof(Node) == 64);
  std::vector<Node> nodes_;
  std::vector<RGB> intensity_;  // cold: the build and tests read it
  std::vector<uint32_t> end_;   // one past each subtree's last node (cold: reconstruction cuts' range queries)
  std::vector<float> rmin_, rmax_;  // empty unless some light is a sphere
  std::vector<MirrorCone> mirror_;  // empty unless some light has a mirror direction
  std::vector<float> light_weight_;  // per VPL index
  LightTreeStats stats_;
};

}  // namespace ml
