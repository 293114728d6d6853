// Reading the files a scene names (scene, include, mesh, texture) defensively: each must be a
// regular file below a size limit. A FIFO would block forever and /dev/zero grow the process
// without end; both are refused with an error naming the file.
#pragma once
#include <cstdint>
#include <string>

namespace ml {

inline constexpr uint64_t kMaxSceneTextBytes = uint64_t(1) << 30;  // XML, OBJ, MTL: 1 GiB
inline constexpr uint64_t kMaxBinaryBytes = uint64_t(8) << 30;     // meshes, images: 8 GiB

// The whole file; throws ml::Error "<what> '<path>' ..." unless it is a regular file of at most
// max_bytes. Opened without blocking and checked on the open descriptor, so a FIFO cannot hang.
std::string read_regular_file(const std::string& path, uint64_t max_bytes, const std::string& what);

}  // namespace ml
