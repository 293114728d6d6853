// Internal to src/io: the second stage of the pbrt-v4 loader, shared by pbrt_scene.cpp (the
// directives, transforms, camera, film), pbrt_shapes.cpp, pbrt_materials.cpp (materials and
// textures) and pbrt_lights.cpp. pbrt's conventions are turned into ours here:
//   - pbrt's camera space is left-handed (+x image-right); ours is Mitsuba's (+x image-left),
//     so world_from_camera gets a mirror in x;
//   - pbrt's BSDFs reflect on both sides; our diffuse, conductor and plastic are one-sided and
//     are wrapped in twosided (Mitsuba's pbrt importers do the same);
//   - pbrt's uv has v = 0 at an image's bottom row (its image lookup flips t), as ours.
#pragma once
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/transform.h"
#include "io/pbrt_parser.h"
#include "scene/bsdf.h"
#include "scene/scene.h"
#include "scene/texture.h"

namespace ml::pbrt {

// Named textures and images, shared by materials.
struct TextureTable {
  std::map<std::string, TextureRef> spectrum;  // Texture "name" "spectrum" ...
  std::map<std::string, TextureRef> scalar;    // Texture "name" "float" ... (grey)
  std::map<std::string, std::shared_ptr<const Image>> images;  // by path and encoding
};

struct LoaderContext {
  Scene& scene;
  std::string main_dir;  // relative file names are resolved against it (pbrt-v4)
  TextureTable textures;
  std::map<std::string, TriangleMesh> ply_files;  // object space, read once per file

  Warnings& warnings() { return scene.warnings; }
  // A file a parameter names: relative to the main scene's folder. Throws at the parameter's
  // line when it does not exist.
  std::string resolve_file(const ParamList& params, const Param& at, const std::string& name) const;
  std::shared_ptr<const Image> image(const ParamList& params, const Param& at, const std::string& path, bool srgb);
};

// What an AreaLightSource directive set for the shapes after it.
struct AreaLightDesc {
  RGB radiance;
  bool twosided = false;
  float power = -1.f;  // > 0: "power" in W, the radiance rescaled per shape to emit it
  Loc loc;
};

// Material "type" params -> a BSDF (coateddiffuse approximated by plastic, unknown types by a
// grey diffuse, each with a warning).
BSDFRef build_material(LoaderContext& ctx, const std::string& type, ParamList& params);
// Texture "name" "spectrum"|"float" "class" params, stored in ctx.textures.
void build_texture(LoaderContext& ctx, const Directive& d, ParamList& params);

// Shape "type" params at `world_from_object` -> world-space meshes (empty: skipped, warned).
// `reverse` is ReverseOrientation.
std::vector<TriangleMesh> build_shape(LoaderContext& ctx, const std::string& type, ParamList& params,
                                      const Transform& world_from_object, bool reverse);

AreaLightDesc read_area_light(LoaderContext& ctx, const Directive& d, ParamList& params);
// LightSource "type" params -> scene.lights (or a warning).
void build_light(LoaderContext& ctx, const std::string& type, ParamList& params, const Transform& world_from_light);

}  // namespace ml::pbrt
