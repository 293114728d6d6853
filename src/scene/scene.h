// The scene as the renderer sees it: world-space meshes, materials, lights, camera, film and
// the integrator settings the scene file asked for. Loaders fill it; build() makes it
// renderable (BVH, light preprocessing, light sampler).
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "accel/accel.h"
#include "core/error.h"
#include "core/sampling.h"
#include "scene/bsdf.h"
#include "scene/camera.h"
#include "scene/enclosure.h"
#include "scene/light.h"
#include "scene/media/medium.h"
#include "scene/mesh.h"

namespace ml {

enum class FilterKind { Box, Tent, Gaussian };
struct FilmDesc {
  int width = 256, height = 256;
  FilterKind filter = FilterKind::Box;
  float filter_radius = 0.5f;   // box 0.5, tent 1, gaussian 2 (stddev 0.5) as in Mitsuba
  float gaussian_stddev = 0.5f;
};

// What the scene file's <integrator> said; the command line overrides it.
struct IntegratorDesc {
  std::string type = "path";
  std::map<std::string, std::string> params;  // name -> value as written
};

// Picks a light in proportion to its power (luminance of power()).
class LightSampler {
 public:
  LightSampler() = default;
  explicit LightSampler(const std::vector<LightPtr>& lights);
  // Returns -1 when the scene has no light.
  int sample(float u, float* pmf) const;
  float pmf(int light) const;

 private:
  Distribution1D dist_;
};

class Scene {
 public:
  std::vector<TriangleMesh> meshes;
  std::vector<BSDFRef> bsdfs;
  std::vector<LightPtr> lights;
  std::vector<MediumRef> media;  // participating media (§3); meshes and the camera index them
  int camera_medium = -1;        // the medium the sensor sits in (-1 = vacuum)
  Camera camera;
  FilmDesc film;
  int spp = 16;  // from the <sampler>
  IntegratorDesc integrator;
  Warnings warnings;
  std::string source;  // file the scene was read from, or "built-in"

  // After loading: checks meshes, builds the BVH, preprocesses lights. Throws ml::Error.
  void build();
  bool built() const { return accel_ != nullptr; }

  bool intersect(const Ray& ray, SurfaceInteraction& si) const;
  bool occluded(const Ray& ray) const { return accel_->occluded(ray); }
  const Accel& accel() const { return *accel_; }
  // Whether anything is a participating medium or an index-matched boundary: such scenes need
  // the volumetric path (integrators/volume_path.h). The surface queries above skip
  // index-matched boundaries (a method that ignores media sees through them, as if the
  // media were vacuum); the *_with_boundaries queries below see every mesh.
  bool has_media() const { return !media.empty() || full_accel_ != nullptr; }
  bool intersect_with_boundaries(const Ray& ray, SurfaceInteraction& si) const;
  const Accel& accel_with_boundaries() const { return full_accel_ ? *full_accel_ : *accel_; }
  const LightSampler& light_sampler() const { return light_sampler_; }
  const std::vector<int>& infinite_lights() const { return infinite_lights_; }
  AABB bounds() const { return bounds_; }
  // Which faces of bounds() geometry closes: what light from infinity cannot reach (enclosure.h).
  const SceneEnclosure& enclosure() const { return enclosure_; }
  Vec3 bounding_center() const { return center_; }
  float bounding_radius() const { return radius_; }
  size_t triangle_count() const;
  SurfaceInteraction interaction(const Ray& ray, const Hit& hit) const;
  std::string to_string() const;

 private:
  std::unique_ptr<Accel> accel_;       // every mesh but the index-matched boundaries
  std::unique_ptr<Accel> full_accel_;  // every mesh; built only when some are index-matched
  LightSampler light_sampler_;
  std::vector<int> infinite_lights_;
  AABB bounds_;
  SceneEnclosure enclosure_;
  Vec3 center_;
  float radius_ = 0;
};

}  // namespace ml
