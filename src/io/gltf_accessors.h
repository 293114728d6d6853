// Internal to src/io: reading glTF accessors (glTF 2.0 spec §3.6) with every offset, stride,
// count and component type checked against its buffer, so that a hostile file gives an error
// naming the accessor instead of a read out of bounds.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "io/gltf_tinygltf.h"

#include "core/vec.h"

namespace ml::gltf {

// Each throws ml::Error "<file>: accessor N (<what>): ..." on a malformed accessor.
std::vector<Vec3> read_vec3(const tinygltf::Model& m, int accessor, const std::string& file, const char* what);
// TEXCOORD_n: float, or normalized unsigned byte / short.
std::vector<Vec2> read_vec2(const tinygltf::Model& m, int accessor, const std::string& file, const char* what);
// Indices: unsigned byte, short or int, each below `vertices`.
std::vector<uint32_t> read_indices(const tinygltf::Model& m, int accessor, size_t vertices, const std::string& file);

}  // namespace ml::gltf
