// Scene loading by file extension (loaders.h).
#include <algorithm>
#include <cctype>
#include <filesystem>

#include "io/loaders.h"

namespace ml {

Scene load_scene(const std::string& path, const LoadOptions& opts) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".xml") return load_mitsuba_xml(path, opts);
  if (ext == ".obj") {
    Scene scene = load_obj_scene(path);
    for (const auto& [name, value] : opts.defines)
      scene.warnings.add("{}: the define {}={} is ignored (an OBJ scene has no $parameters)", path, name, value);
    return scene;
  }
  if (ext == ".pbrt") return load_pbrt(path, opts);
  if (ext == ".gltf" || ext == ".glb") return load_gltf(path, opts);
  fail("'{}': unsupported scene format '{}' (supported: .xml (Mitsuba 0.6/3), .obj (Wavefront OBJ/MTL), .pbrt "
       "(pbrt-v4), .gltf/.glb (glTF 2.0))",
       path,
       ext.empty() ? std::string("no extension") : ext);
}

}  // namespace ml
