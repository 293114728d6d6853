// Triangle meshes in world space. Every shape of a scene file (obj, ply, rectangle, disk,
// cube, sphere) ends up as one of these, its transform already applied.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec.h"

namespace ml {

struct TriangleMesh {
  std::string name;             // where it came from, for messages ("meshes/floor.obj")
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;    // per vertex, or empty: flat shading with the face normal
  std::vector<Vec2> uvs;        // per vertex, or empty
  std::vector<uint32_t> indices;  // 3 per triangle
  int bsdf = -1;                // index into Scene::bsdfs
  int light = -1;               // index into Scene::lights when the mesh is an area emitter
  // Media on either side (indices into Scene::media, -1 = vacuum), Mitsuba's interior/exterior:
  // interior is behind the winding normal. A mesh with neither is no medium transition: a ray
  // crossing or leaving it stays in the medium it was in.
  int interior = -1, exterior = -1;
  bool medium_transition = false;
  // No surface, only a boundary between media (0.6: a shape with a medium and no bsdf; 3: a
  // `null` bsdf): light passes unchanged. `bsdf` still names a valid BSDF that nothing uses.
  bool index_matched = false;

  size_t triangle_count() const { return indices.size() / 3; }
  float triangle_area(size_t tri) const;
  // Unnormalised face normal from the winding (cross(p1 - p0, p2 - p0)).
  Vec3 face_normal(size_t tri) const;
  AABB bounds() const;
  float surface_area() const;
  // Drops triangles of zero area or with non-finite vertices; returns how many were removed.
  size_t remove_degenerate_triangles();
  // Throws ml::Error naming the mesh when an index is out of range or sizes disagree.
  void validate() const;
};

}  // namespace ml
