// Triangle meshes for Mitsuba 3's built-in shapes, in object space as Mitsuba defines them
// (mitsuba3 src/shapes/*.cpp), and the mesh operations the scene loaders share.
// uvs are in our convention (v = 0 at the bottom of an image, scene/texture.h): Mitsuba's
// parameterisation with v replaced by 1 - v.
#pragma once
#include "core/transform.h"
#include "scene/camera.h"
#include "scene/mesh.h"

namespace ml {

// [-1, 1]^2 at z = 0, normal +z; Mitsuba's uv = ((x + 1) / 2, (y + 1) / 2). 2 triangles.
TriangleMesh make_rectangle_mesh();
// Unit disk at z = 0, normal +z, as a fan of `segments` triangles; Mitsuba's uv = (r, phi / 2pi).
TriangleMesh make_disk_mesh(int segments = 64);
// Mitsuba's cube: [-1, 1]^3, 24 vertices (flat normals per face, pointing out), 12 triangles,
// each face mapped onto [0, 1]^2.
TriangleMesh make_cube_mesh();
// Unit sphere at the origin, outward normals, `segments` around the z axis by `rings` from pole
// to pole (2 * segments * (rings - 1) triangles); Mitsuba's uv = (phi / 2pi, theta / pi).
TriangleMesh make_sphere_mesh(int segments = 48, int rings = 24);

// Positions by `t`, vertex normals by its inverse transpose (normalised): what Mitsuba does to a
// mesh's to_world, so with a negative determinant the winding (the face normal) turns over while
// the vertex normals keep pointing the way the transformed surface faces.
void transform_mesh(TriangleMesh& mesh, const Transform& t);
// Mitsuba 3's recompute_vertex_normals for meshes read without normals: face normals summed
// with the corner angle as weight (Thuermer & Wuethrich 1998), normalised. Vertices no face
// touches get (1, 0, 0), as in Mitsuba.
void compute_vertex_normals(TriangleMesh& mesh);
// flip_normals: the face normals (winding) and the vertex normals both turn over.
void flip_mesh_normals(TriangleMesh& mesh);
// Turns every triangle whose winding disagrees with its vertex normals (their sum) around, so
// that geometric and shading normals agree; for the analytic shapes, whose geometric normal
// Mitsuba defines to be the shading normal.
void orient_faces_to_normals(TriangleMesh& mesh);

// The default camera of the scene formats that may have none (OBJ, glTF): on the +z side of
// `box`, looking along -z at its centre, the box's nearest face filling a film of width x height
// with a horizontal fov of fov_deg and a 5% margin. Returns the eye.
Vec3 frame_box(Camera& cam, const AABB& box, int width, int height, float fov_deg);

}  // namespace ml
