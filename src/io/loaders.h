// Scene loaders. Each throws ml::Error with the file, the line or element, and what is wrong;
// each records what it could not represent in Scene::warnings (element, file, line, substitute).
#pragma once
#include <map>
#include <string>

#include "scene/scene.h"

namespace ml {

struct LoadOptions {
  std::map<std::string, std::string> defines;  // -D name=value, for Mitsuba's $name
};

// Picks the loader by extension: .xml (Mitsuba 0.6/3), .obj, .ply (a bare mesh), .pbrt, .gltf/.glb. Does not call Scene::build().
Scene load_scene(const std::string& path, const LoadOptions& opts = {});
Scene load_mitsuba_xml(const std::string& path, const LoadOptions& opts = {});
// A bare OBJ/MTL: twosided materials from Kd/Ks/Ns/Ke/map_Kd/d, a default camera framing the
// scene and, when nothing emits, a default light; both are reported as warnings.
Scene load_obj_scene(const std::string& path);
// pbrt-v4 scenes (pbrt_*.cpp): the directives, shapes, materials and lights the shared scenes
// use; what is approximated or ignored is a warning naming the file and line.
Scene load_pbrt(const std::string& path, const LoadOptions& opts = {});
// glTF 2.0 (.gltf with external or data-URI buffers, .glb), by Debian's tinygltf: meshes, the
// node hierarchy, metallic-roughness materials as `principled`, emissive materials as area
// lights, KHR_lights_punctual, the first perspective camera (gltf_scene.cpp).
Scene load_gltf(const std::string& path, const LoadOptions& opts = {});
// The built-in Cornell box (Bitterli geometry, the reference scene of ../shared/references).
Scene builtin_cornell_box();

// Mesh readers used by the scene loaders; vertices are in object space.
TriangleMesh read_obj_mesh(const std::string& path);   // all groups merged, no materials
TriangleMesh read_ply_mesh(const std::string& path);   // ASCII and binary (both endians)
// The same, recording what was skipped or substituted (PLY properties and elements not used,
// OBJ faces dropped, normals/uvs present on only some vertices) in `warnings`; the overloads
// above print those warnings to stderr instead.
TriangleMesh read_obj_mesh(const std::string& path, Warnings& warnings);
TriangleMesh read_ply_mesh(const std::string& path, Warnings& warnings);

}  // namespace ml
