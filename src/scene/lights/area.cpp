// Area emitter (Mitsuba `area`): constant `radiance` (W m^-2 sr^-1) leaving every triangle of one
// mesh, one-sided: only on the side of the shading normal (the interpolated vertex normal where
// the mesh has normals, else the face normal from the winding), as Mitsuba's area emitter does.
//
// Sampling: a triangle in proportion to its area (Distribution1D), then uniform barycentrics, so
// points are uniform by area over the whole mesh with pdf 1/A.
//   sample_li converts that to solid angle at the receiver, pdf = d^2 / (|cos_g| A), where cos_g
//     is taken with the geometric (face) normal: that is the Jacobian dA -> dw, exact even where
//     shading normals bend away from the faces.
//   sample_le adds a cosine-weighted direction around the emitting normal (Mitsuba's
//     area::sample_ray), so weight = L cos / (pdf_pos pdf_dir) = pi A L = power() for every ray.
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "core/error.h"
#include "core/sampling.h"
#include "scene/lights.h"

namespace ml {
namespace {

class AreaLight final : public Light {
 public:
  AreaLight(const TriangleMesh& mesh, RGB radiance) : mesh_(mesh), radiance_(radiance) {
    const std::string& name = mesh_.name;
    if (!radiance_.is_finite() || radiance_.has_negative())
      fail("area light on mesh '{}': radiance ({}, {}, {}) must be finite and non-negative", name, radiance.r,
           radiance.g, radiance.b);
    mesh_.validate();  // names the mesh on bad indices or mismatched attribute sizes
    const size_t n = mesh_.triangle_count();
    std::vector<float> areas(n, 0.f);
    double total = 0;
    for (size_t t = 0; t < n; ++t) {
      float a = mesh_.triangle_area(t);
      // Degenerate or non-finite triangles keep weight 0 and are never sampled.
      if (!(a > 0.f) || !std::isfinite(a)) continue;
      areas[t] = a;
      total += a;
      for (int k = 0; k < 3; ++k) bounds_.expand(mesh_.positions[mesh_.indices[3 * t + k]]);
    }
    if (!(total > 0.0) || !std::isfinite(total))
      fail("area light on mesh '{}': the emitter has zero surface area ({} triangles)", name, n);
    area_ = float(total);
    tri_dist_ = Distribution1D(areas);
    // Pad the bounds by a few ulps of the coordinates so that hit points computed by the
    // caller (barycentric interpolation, rounding) are never rejected by pdf_li.
    float mag = std::max(max_component(vmax(bounds_.hi, -bounds_.lo)), max_component(bounds_.extent()));
    Vec3 pad(1e-4f * mag + 1e-30f);
    bounds_.lo -= pad;
    bounds_.hi += pad;
  }

  LightKind kind() const override { return LightKind::Area; }

  LightSampleLi sample_li(const Vec3& ref, Vec2 u) const override {
    LightSampleLi s;
    SurfacePoint sp = sample_point(u);
    Vec3 d = sp.p - ref;
    float dist2 = dot(d, d);
    if (!(dist2 > 0.f) || !std::isfinite(dist2)) return s;
    float dist = std::sqrt(dist2);
    s.wi = d / dist;
    float cos_light = absdot(sp.ng, s.wi);
    if (!(cos_light > 0.f)) return s;  // grazing: the solid-angle density is unbounded
    s.dist = dist;
    s.p = sp.p;
    s.n = sp.ng;
    s.ns = sp.ns;
    s.L = le(sp.ns, -s.wi);
    s.pdf = dist2 / (cos_light * area_);
    return s;
  }

  // p_light must be where the ray (ref, wi) meets this light (as Scene::intersect reports it) and
  // n_light its geometric normal (SurfaceInteraction::ng; only |cos| is used). A direction that
  // misses the light shows up as a point off the light, which gets density 0.
  float pdf_li(const Vec3& ref, const Vec3& wi, const Vec3& p_light, const Vec3& n_light) const override {
    float nlen2 = length_squared(n_light);
    if (!(nlen2 > 0.f) || !std::isfinite(nlen2) || !is_finite(p_light)) return 0.f;
    for (int k = 0; k < 3; ++k)
      if (p_light[k] < bounds_.lo[k] || p_light[k] > bounds_.hi[k]) return 0.f;
    Vec3 d = p_light - ref;
    float dist2 = dot(d, d);
    if (!(dist2 > 0.f) || dot(d, wi) <= 0.f) return 0.f;
    float cos_light = absdot(n_light, wi) / std::sqrt(nlen2);
    if (!(cos_light > 0.f)) return 0.f;
    return dist2 / (cos_light * area_);
  }

  RGB le(const Vec3& n, const Vec3& w) const override { return dot(n, w) > 0.f ? radiance_ : RGB(0.f); }

  LightSampleLe sample_le(Vec2 u_pos, Vec2 u_dir) const override {
    LightSampleLe s;
    SurfacePoint sp = sample_point(u_pos);
    Vec3 local = square_to_cosine_hemisphere(u_dir);
    s.p = sp.p;
    s.n = sp.ns;
    s.dir = normalize(Frame::from_normal(sp.ns).to_world(local));
    s.pdf_pos = 1.f / area_;
    s.pdf_dir = cosine_hemisphere_pdf(local);
    // L cos / ((1/A) (cos/pi)) = pi A L, written without the cosines so that no rounding of
    // cos/cos makes the weight differ from power().
    s.weight = radiance_ * (kPi * area_);
    return s;
  }

  std::optional<float> pdf_le_dir(const Vec3& n, const Vec3& dir) const override {
    return std::max(dot(n, dir), 0.f) * kInvPi;  // cosine-weighted about the emitting normal
  }

  RGB power() const override { return radiance_ * (kPi * area_); }

  LightParams params() const override {
    LightParams p;
    p.kind = LightKind::Area;
    p.value = radiance_;
    return p;
  }
  std::string to_string() const override {
    return fmt::format("area[mesh='{}', triangles={}, area={}, radiance=({}, {}, {}), normals={}]", mesh_.name,
                       mesh_.triangle_count(), area_, radiance_.r, radiance_.g, radiance_.b,
                       mesh_.normals.empty() ? "face" : "vertex");
  }

 private:
  struct SurfacePoint {
    Vec3 p;
    Vec3 ng;  // unit face normal, turned to the emitting side
    Vec3 ns;  // unit shading normal: the emitting side
  };

  SurfacePoint sample_point(Vec2 u) const {
    float u_remapped = 0.f;
    size_t t = tri_dist_.sample_discrete(u.x, nullptr, &u_remapped);
    Vec2 b = square_to_uniform_triangle(Vec2(u_remapped, u.y));
    float b1 = b.x, b2 = b.y, b0 = 1.f - b1 - b2;
    uint32_t i0 = mesh_.indices[3 * t], i1 = mesh_.indices[3 * t + 1], i2 = mesh_.indices[3 * t + 2];
    SurfacePoint sp;
    sp.p = mesh_.positions[i0] * b0 + mesh_.positions[i1] * b1 + mesh_.positions[i2] * b2;
    sp.ng = normalize(mesh_.face_normal(t));
    sp.ns = sp.ng;
    // Same rule as Scene::interaction, so that le(si.ns, w) and sampling agree on the side.
    if (!mesh_.normals.empty()) {
      Vec3 n = mesh_.normals[i0] * b0 + mesh_.normals[i1] * b1 + mesh_.normals[i2] * b2;
      float len = length(n);
      if (len > 0 && std::isfinite(len)) sp.ns = n / len;
    }
    if (dot(sp.ng, sp.ns) < 0.f) sp.ng = -sp.ng;
    return sp;
  }

  TriangleMesh mesh_;
  RGB radiance_;
  Distribution1D tri_dist_;
  float area_ = 0;
  AABB bounds_;
};

}  // namespace

LightPtr make_area_light(const TriangleMesh& mesh, RGB radiance) { return std::make_unique<AreaLight>(mesh, radiance); }

}  // namespace ml
