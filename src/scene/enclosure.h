// Which faces of the scene's bounding box are closed by geometry, and so which directions no
// light from infinity (environment, directional lights) can arrive from at a point inside.
//
// Why: Lightcuts bounds visibility by 1 (Walter et al. 2005 §4.2; §6.2 of the report), so a
// cluster of environment directions that the scene itself blocks for every receiver is still
// refined down to single lights, each paying a shadow ray that returns "occluded" (in a
// courtyard like Sponza's, most directional clusters lie below the horizon, where the floor
// and outer walls stop them; figures in bench/RESULTS.md, "Figures from source comments").
//
// The test is geometry, not a heuristic. A ray from a point strictly inside the box that
// escapes to infinity must cross the box's boundary; if it crosses a face that is tiled without
// holes by scene triangles lying in that face's plane, it hits one of them there (or something
// before). A face counts as closed only when the triangles of one orientation in its plane form
// a proper tiling of the face rectangle: every interior edge shared by exactly two triangles
// with opposite directions and identical 3D end points (no T-junctions, overlaps, gaps or
// cracks) and the unshared edges covering each side of the rectangle once, in the direction
// the orientation implies. By the winding-number argument every point of the face then lies in
// a triangle, and the triangles form one continuous surface over it, which a ray from inside
// crossing the face must cross (intermediate value theorem). Anything less (extra coplanar
// triangles, a T-junction, a hole) leaves the face open, which is conservative: it only
// forgoes the culling.
//
// Tolerance: modelled boxes are flat to a few ulps only, so vertices within tol = 16 ulps of the
// coordinates' magnitude of the plane, or of a side, count as on it; from points nearer a face
// than a margin (1e-4 of the size, 1e-3 of the magnitude, at least 2^-14) no direction that is
// not moving strictly away from that face is claimed. What this can get wrong is a ray through
// a gap narrower than tol along the box's edges, or one hitting exactly a shared edge where the
// ray-triangle test is not watertight: sets of (near) measure zero, below the scale of the
// ray-origin offsets every shadow ray uses.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "core/vec.h"
#include "scene/mesh.h"

namespace ml {

class SceneEnclosure {
 public:
  SceneEnclosure() = default;
  // Finds the closed faces of `bounds` (the scene's box: the union of the meshes' boxes).
  static SceneEnclosure find(const std::vector<TriangleMesh>& meshes, const AABB& bounds);

  // Face f = 2 axis + (0: the low side, 1: the high side).
  bool closed(int face) const { return closed_[size_t(face)]; }
  bool any_closed() const { return any_closed_; }
  // True when every ray from every point of the box [x_lo, x_hi] (a receiver: x_lo = x_hi)
  // whose direction lies in the cone spanned by the box of directions [d_lo, d_hi] leaves the
  // bounds through closed faces, i.e. is blocked by the scene. Conservative: false whenever
  // unsure (a point near or outside a face, a box of directions holding the origin).
  bool blocks(const Vec3& x_lo, const Vec3& x_hi, const Vec3& d_lo, const Vec3& d_hi) const;
  bool blocks(const Vec3& x, const Vec3& d_lo, const Vec3& d_hi) const { return blocks(x, x, d_lo, d_hi); }
  bool blocks(const Vec3& x, const Vec3& dir) const { return blocks(view(x), dir); }
  // One point's part of the test, computed once: brute force asks it for every directional
  // VPL of every receiver.
  struct View {
    Vec3 x;
    std::array<float, 6> h{};  // distance to each face's plane
    bool claims = false;       // some face is closed and x is inside the box
  };
  View view(const Vec3& x) const;
  // blocks(x, dir) for one direction (the same claim, the same margins).
  bool blocks(const View& v, const Vec3& dir) const;
  // blocks(x, d_lo, d_hi) from a view of x (Lightcuts' directional clusters, per receiver).
  bool blocks(const View& v, const Vec3& d_lo, const Vec3& d_hi) const;
  // "-y +x ..." (the closed faces), or "none".
  std::string to_string() const;

 private:
  // The box test with the points' distances to the six face planes given.
  bool blocks_from(const Vec3& x_lo, const Vec3& x_hi, const std::array<float, 6>& h_lo,
                   const std::array<float, 6>& h_hi, const Vec3& d_lo, const Vec3& d_hi) const;
  AABB box_;
  float margin_ = 0;  // points nearer a face than this treat it as open (ray-origin offsets)
  std::array<bool, 6> closed_{};
  bool any_closed_ = false;
};

// Whether the triangles of `meshes` lying in the plane of face `face` of `box` (within tol)
// tile that face (the file comment's test). Exposed for tests.
bool face_is_tiled(const std::vector<TriangleMesh>& meshes, const AABB& box, int face, float tol);

}  // namespace ml
