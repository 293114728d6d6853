#include "scene/enclosure.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <limits>
#include <utility>

namespace ml {

namespace {

// A vertex near the face's plane: its two in-plane coordinates, and its 3D position as exact
// bit patterns (-0 folded into +0), so that edges pair only where triangles share vertices
// exactly and the tiled surface has no cracks.
struct P2 {
  float u, v;
  std::array<uint32_t, 3> id;
};
uint32_t bits(float f) { return std::bit_cast<uint32_t>(f + 0.f); }

// A directed edge, ordered for sorting and binary search.
using EdgeKey = std::array<uint32_t, 6>;
EdgeKey key(const P2& a, const P2& b) { return {a.id[0], a.id[1], a.id[2], b.id[0], b.id[1], b.id[2]}; }

struct Rect {
  float u0, u1, v0, v1;
  float tol;  // how far vertices may lie from the plane and from the sides
};

// Whether triangles all of orientation `orient` (+1: counter-clockwise in (u, v)) tile the
// rectangle: interior edges paired with their reverses, unpaired edges covering each side
// once, running the way the rectangle's boundary runs for that orientation.
bool tiles(const std::vector<std::array<P2, 3>>& tris, int orient, const Rect& r) {
  if (tris.empty()) return false;
  std::vector<std::pair<EdgeKey, std::pair<P2, P2>>> edges;
  edges.reserve(3 * tris.size());
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) edges.push_back({key(t[k], t[(k + 1) % 3]), {t[k], t[(k + 1) % 3]}});
  std::sort(edges.begin(), edges.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (size_t i = 1; i < edges.size(); ++i)
    if (edges[i].first == edges[i - 1].first) return false;  // two triangles on one side of an edge: overlap
  auto has = [&](const EdgeKey& k) {
    auto it = std::lower_bound(edges.begin(), edges.end(), k, [](const auto& e, const EdgeKey& x) { return e.first < x; });
    return it != edges.end() && it->first == k;
  };
  // Sides: 0 bottom (v = v0, runs +u), 1 right (u = u1, +v), 2 top (v = v1, -u), 3 left (u = u0, -v),
  // for orient = +1; all reversed for -1.
  std::array<std::vector<std::pair<float, float>>, 4> sides;
  for (const auto& [k, e] : edges) {
    const P2 &a = e.first, &b = e.second;
    if (has(key(b, a))) continue;  // interior: its reverse belongs to the neighbour
    int side = -1;
    float from = 0, to = 0;
    auto near = [&](float p, float q) { return std::abs(p - q) <= r.tol; };
    if (near(a.v, r.v0) && near(b.v, r.v0)) side = 0, from = a.u, to = b.u;
    else if (near(a.u, r.u1) && near(b.u, r.u1)) side = 1, from = a.v, to = b.v;
    else if (near(a.v, r.v1) && near(b.v, r.v1)) side = 2, from = -a.u, to = -b.u;
    else if (near(a.u, r.u0) && near(b.u, r.u0)) side = 3, from = -a.v, to = -b.v;
    if (side < 0) return false;  // an unshared edge inside the face: a hole or a T-junction
    if (orient < 0) std::swap(from, to);
    if (!(from < to)) return false;  // runs against the boundary
    sides[size_t(side)].push_back({from, to});
  }
  const std::array<std::pair<float, float>, 4> span = {
      std::pair{r.u0, r.u1}, std::pair{r.v0, r.v1}, std::pair{-r.u1, -r.u0}, std::pair{-r.v1, -r.v0}};
  for (size_t s = 0; s < 4; ++s) {
    auto& iv = sides[s];
    std::sort(iv.begin(), iv.end());
    if (iv.empty() || std::abs(iv.front().first - span[s].first) > r.tol) return false;
    float at = iv.front().first;
    for (const auto& [from, to] : iv) {
      if (from != at) return false;  // a gap or an overlap along the side (shared vertices match exactly)
      at = to;
    }
    if (std::abs(at - span[s].second) > r.tol) return false;
  }
  return true;
}

// The range of d / o over d in [d_lo, d_hi] and o in (o_lo, o_hi], 0 <= o_lo < o_hi: where a
// direction's in-plane component lands per unit of distance to the plane.
std::pair<float, float> ratio_range(float d_lo, float d_hi, float o_lo, float o_hi) {
  const float lo = d_lo >= 0.f ? d_lo / o_hi : (o_lo > 0.f ? d_lo / o_lo : -kInfinity);
  const float hi = d_hi <= 0.f ? d_hi / o_hi : (o_lo > 0.f ? d_hi / o_lo : kInfinity);
  return {lo, hi};
}

}  // namespace

bool face_is_tiled(const std::vector<TriangleMesh>& meshes, const AABB& box, int face, float tol) {
  const int a = face / 2, ua = (a + 1) % 3, va = (a + 2) % 3;
  const float c = face % 2 ? box.hi[a] : box.lo[a];
  const Rect r{box.lo[ua], box.hi[ua], box.lo[va], box.hi[va], tol};
  if (!(r.u0 < r.u1 && r.v0 < r.v1)) return false;  // a flat box has no rectangle to close
  std::array<std::vector<std::array<P2, 3>>, 2> by_orient;  // counter-clockwise, clockwise
  for (const TriangleMesh& m : meshes) {
    if (m.index_matched) continue;  // a boundary between media stops no light
    for (size_t t = 0; t < m.triangle_count(); ++t) {
      std::array<P2, 3> q;
      bool in_plane = true;
      for (int k = 0; k < 3 && in_plane; ++k) {
        const Vec3& p = m.positions[m.indices[3 * t + size_t(k)]];
        in_plane = std::abs(p[a] - c) <= tol;
        q[size_t(k)] = P2{p[ua] + 0.f, p[va] + 0.f, {bits(p.x), bits(p.y), bits(p.z)}};
      }
      if (!in_plane) continue;
      const float area2 = (q[1].u - q[0].u) * (q[2].v - q[0].v) - (q[1].v - q[0].v) * (q[2].u - q[0].u);
      if (area2 > 0.f) by_orient[0].push_back(q);
      else if (area2 < 0.f) by_orient[1].push_back(q);
    }
  }
  return tiles(by_orient[0], 1, r) || tiles(by_orient[1], -1, r);
}

SceneEnclosure SceneEnclosure::find(const std::vector<TriangleMesh>& meshes, const AABB& bounds) {
  SceneEnclosure e;
  e.box_ = bounds;
  if (!bounds.valid()) return e;
  float extent = 0.f, magnitude = 0.f;
  for (int k = 0; k < 3; ++k) {
    extent = std::max(extent, bounds.hi[k] - bounds.lo[k]);
    magnitude = std::max({magnitude, std::abs(bounds.lo[k]), std::abs(bounds.hi[k])});
  }
  // Modelled boxes are flat only to a few ulps (Sponza's floor: y = -0.906687 and -0.906688,
  // one ulp apart): vertices within 16 ulps of the coordinates' magnitude count as on a face.
  // Any more would let real slits through (a 100-unit box at x = 10^4 with tol = 1e-5 of the
  // magnitude closed a face over a 9 cm gap).
  const float tol = 16.f * std::numeric_limits<float>::epsilon() * magnitude;
  // Ray origins move off surfaces by ~256 ulps of their coordinates, or 2^-16 near zero
  // (offset_ray_origin): keep well clear of that, of tol, and of rounding in blocks().
  e.margin_ = std::max({1e-4f * extent, 1e-3f * magnitude, 0x1p-14f});
  for (int f = 0; f < 6; ++f) {
    e.closed_[size_t(f)] = face_is_tiled(meshes, bounds, f, tol);
    e.any_closed_ = e.any_closed_ || e.closed_[size_t(f)];
  }
  return e;
}

bool SceneEnclosure::blocks(const Vec3& x_lo, const Vec3& x_hi, const Vec3& d_lo, const Vec3& d_hi) const {
  if (!any_closed()) return false;
  for (int k = 0; k < 3; ++k)
    if (!(x_lo[k] >= box_.lo[k] && x_hi[k] <= box_.hi[k])) return false;  // not inside: no claim
  // How far the points are from each face's plane.
  std::array<float, 6> h_min, h_max;
  for (int f = 0; f < 6; ++f) {
    const int a = f / 2;
    h_min[size_t(f)] = f % 2 ? box_.hi[a] - x_hi[a] : x_lo[a] - box_.lo[a];
    h_max[size_t(f)] = f % 2 ? box_.hi[a] - x_lo[a] : x_hi[a] - box_.lo[a];
  }
  return blocks_from(x_lo, x_hi, h_min, h_max, d_lo, d_hi);
}

bool SceneEnclosure::blocks(const View& v, const Vec3& d_lo, const Vec3& d_hi) const {
  return v.claims && blocks_from(v.x, v.x, v.h, v.h, d_lo, d_hi);
}

bool SceneEnclosure::blocks_from(const Vec3& x_lo, const Vec3& x_hi, const std::array<float, 6>& h_lo,
                                 const std::array<float, 6>& h_hi, const Vec3& d_lo, const Vec3& d_hi) const {
  if (d_lo.x <= 0.f && d_hi.x >= 0.f && d_lo.y <= 0.f && d_hi.y >= 0.f && d_lo.z <= 0.f && d_hi.z >= 0.f)
    return false;  // the cone is every direction
  for (int f = 0; f < 6; ++f) {
    const int a = f / 2;
    const bool high = f % 2;
    // How far the points are from the face's plane, and how fast directions move toward it.
    const float h_min = h_lo[size_t(f)], h_max = h_hi[size_t(f)];
    const float o_lo = high ? d_lo[a] : -d_hi[a], o_hi = high ? d_hi[a] : -d_lo[a];
    if (o_hi < 0.f) continue;  // every direction moves away from f
    // On or near f (a receiver on it may have its shadow-ray origin offset to the outside)
    // and not moving strictly away from it: no claim. NaN directions end here too.
    if (!(h_min > margin_) || !(o_hi >= 0.f)) return false;
    if (o_hi == 0.f) continue;              // parallel to f, away from it: never reaches it
    if (closed_[size_t(f)]) continue;       // they all hit its tiles
    // An open face: do the rays reach its plane inside the face? A ray of direction d from x
    // meets it at x_b + h d_b / o, o the outward component.
    const float o0 = std::max(o_lo, 0.f);
    bool reaches = true;
    for (int b : {(a + 1) % 3, (a + 2) % 3}) {
      const auto [r_lo, r_hi] = ratio_range(d_lo[b], d_hi[b], o0, o_hi);
      float s_lo = 0.f, s_hi = 0.f;  // the range of h r over h in [h_min, h_max], r in [r_lo, r_hi]
      if (h_max > 0.f) {
        s_lo = r_lo < 0.f ? h_max * r_lo : h_min * r_lo;
        s_hi = r_hi > 0.f ? h_max * r_hi : h_min * r_hi;
      }
      // (NaN compares false: it counts as reaching.)
      if (x_hi[b] + s_hi < box_.lo[b] - margin_ || x_lo[b] + s_lo > box_.hi[b] + margin_) reaches = false;
    }
    if (reaches) return false;
  }
  return true;
}

SceneEnclosure::View SceneEnclosure::view(const Vec3& x) const {
  View v;
  v.x = x;
  v.claims = any_closed_;
  for (int k = 0; k < 3; ++k) v.claims = v.claims && x[k] >= box_.lo[k] && x[k] <= box_.hi[k];
  for (int f = 0; f < 6; ++f) {
    const int a = f / 2;
    v.h[size_t(f)] = f % 2 ? box_.hi[a] - x[a] : x[a] - box_.lo[a];
  }
  return v;
}

bool SceneEnclosure::blocks(const View& v, const Vec3& d) const {
  if (!v.claims || !(d.x != 0.f || d.y != 0.f || d.z != 0.f)) return false;  // (a zero direction is none)
  for (int f = 0; f < 6; ++f) {
    const int a = f / 2;
    const float o = f % 2 ? d[a] : -d[a];  // outward component
    if (o < 0.f) continue;
    if (!(v.h[size_t(f)] > margin_) || !(o >= 0.f)) return false;  // near f and not moving away; NaN
    if (o == 0.f || closed_[size_t(f)]) continue;
    // An open face: is the plane hit inside it (with the margin's slack)?
    const float t = v.h[size_t(f)] / o;
    bool inside = true;
    for (int b : {(a + 1) % 3, (a + 2) % 3}) {
      const float p = v.x[b] + t * d[b];
      if (p < box_.lo[b] - margin_ || p > box_.hi[b] + margin_) inside = false;
    }
    if (inside) return false;
  }
  return true;
}

std::string SceneEnclosure::to_string() const {
  std::string s;
  for (int f = 0; f < 6; ++f) {
    if (!closed_[size_t(f)]) continue;
    if (!s.empty()) s += ' ';
    s += f % 2 ? '+' : '-';
    s += char('x' + f / 2);
  }
  return s.empty() ? "none" : s;
}

}  // namespace ml
