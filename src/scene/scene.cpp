#include "scene/scene.h"

#include <fmt/format.h>

namespace ml {

LightSampler::LightSampler(const std::vector<LightPtr>& lights) {
  std::vector<float> w(lights.size());
  for (size_t i = 0; i < lights.size(); ++i) w[i] = std::max(0.f, lights[i]->power().luminance());
  dist_ = Distribution1D(w);
}

int LightSampler::sample(float u, float* pmf_out) const {
  if (dist_.size() == 0) return -1;
  return int(dist_.sample_discrete(u, pmf_out));
}

float LightSampler::pmf(int light) const { return dist_.size() ? dist_.pmf(size_t(light)) : 0.f; }

void Scene::build() {
  size_t dropped = 0;
  for (TriangleMesh& m : meshes) {
    m.validate();
    dropped += m.remove_degenerate_triangles();
    if (m.bsdf < 0 || size_t(m.bsdf) >= bsdfs.size()) fail("mesh '{}' has no material", m.name);
  }
  if (dropped) warnings.add("dropped {} degenerate triangles (zero area or non-finite vertices)", dropped);
  if (lights.empty()) warnings.add("the scene has no emitters: every method renders it black");
  bounds_ = AABB();
  for (const TriangleMesh& m : meshes)
    if (m.triangle_count()) bounds_.expand(m.bounds());
  if (!bounds_.valid()) {
    bounds_.expand(Vec3(-1.f));
    bounds_.expand(Vec3(1.f));
  }
  enclosure_ = SceneEnclosure::find(meshes, bounds_);
  center_ = bounds_.center();
  radius_ = std::max(1e-3f, length(bounds_.extent()) * 0.5f);
  for (const TriangleMesh& m : meshes)
    for (int med : {m.interior, m.exterior})
      if (med < -1 || med >= int(media.size())) fail("mesh '{}' names medium {} of {}", m.name, med, media.size());
  if (camera_medium < -1 || camera_medium >= int(media.size())) fail("the camera names medium {} of {}", camera_medium, media.size());
  std::vector<AccelMesh> geometry, surfaces;
  geometry.reserve(meshes.size());
  bool any_boundary = false;
  for (const TriangleMesh& m : meshes) {
    geometry.push_back(AccelMesh{m.positions, m.indices});
    // An empty mesh in the surface BVH keeps the mesh ids of the full one.
    surfaces.push_back(m.index_matched ? AccelMesh{} : geometry.back());
    any_boundary |= m.index_matched;
  }
  accel_ = std::make_unique<Accel>(any_boundary ? surfaces : geometry);
  full_accel_.reset();
  if (any_boundary) full_accel_ = std::make_unique<Accel>(geometry);
  infinite_lights_.clear();
  for (size_t i = 0; i < lights.size(); ++i) {
    lights[i]->preprocess(center_, radius_);
    if (lights[i]->is_infinite()) infinite_lights_.push_back(int(i));
  }
  light_sampler_ = LightSampler(lights);
  camera.width = film.width;
  camera.height = film.height;
  camera.update();
}

SurfaceInteraction Scene::interaction(const Ray& ray, const Hit& hit) const {
  const TriangleMesh& m = meshes[hit.mesh];
  SurfaceInteraction si;
  uint32_t i0 = m.indices[3 * hit.prim], i1 = m.indices[3 * hit.prim + 1], i2 = m.indices[3 * hit.prim + 2];
  float b0 = 1.f - hit.b1 - hit.b2;
  const Vec3 &p0 = m.positions[i0], &p1 = m.positions[i1], &p2 = m.positions[i2];
  si.p = p0 * b0 + p1 * hit.b1 + p2 * hit.b2;
  si.ng = normalize(cross(p1 - p0, p2 - p0));
  Vec3 ns = si.ng;
  if (!m.normals.empty()) {
    Vec3 n = m.normals[i0] * b0 + m.normals[i1] * hit.b1 + m.normals[i2] * hit.b2;
    float len = length(n);
    if (len > 0 && std::isfinite(len)) ns = n / len;
  }
  si.shading = Frame::from_normal(ns);
  if (!m.uvs.empty()) si.uv = m.uvs[i0] * b0 + m.uvs[i1] * hit.b1 + m.uvs[i2] * hit.b2;
  else si.uv = Vec2(hit.b1, hit.b2);  // Mitsuba's convention for meshes without uvs
  si.t = hit.t;
  (void)ray;
  si.mesh = hit.mesh;
  si.prim = hit.prim;
  si.bsdf = bsdfs[size_t(m.bsdf)].get();
  si.light = m.light;
  return si;
}

bool Scene::intersect(const Ray& ray, SurfaceInteraction& si) const {
  Hit hit;
  if (!accel_->intersect(ray, hit)) return false;
  si = interaction(ray, hit);
  return true;
}

bool Scene::intersect_with_boundaries(const Ray& ray, SurfaceInteraction& si) const {
  Hit hit;
  if (!accel_with_boundaries().intersect(ray, hit)) return false;
  si = interaction(ray, hit);
  return true;
}

size_t Scene::triangle_count() const {
  size_t n = 0;
  for (const auto& m : meshes) n += m.triangle_count();
  return n;
}

std::string Scene::to_string() const {
  std::string s = fmt::format("scene '{}': {} meshes, {} triangles, {} materials, {} lights\n  {}\n", source, meshes.size(),
                              triangle_count(), bsdfs.size(), lights.size(), camera.to_string());
  for (size_t i = 0; i < bsdfs.size(); ++i) s += fmt::format("  bsdf {}: {}\n", i, bsdfs[i]->to_string());
  for (size_t i = 0; i < lights.size(); ++i) s += fmt::format("  light {}: {}\n", i, lights[i]->to_string());
  for (size_t i = 0; i < media.size(); ++i) s += fmt::format("  medium {}: {}\n", i, media[i]->to_string());
  if (camera_medium >= 0) s += fmt::format("  the camera is in medium {}\n", camera_medium);
  s += fmt::format("  bounding box faces closed by geometry: {}\n", enclosure_.to_string());
  return s;
}

}  // namespace ml
