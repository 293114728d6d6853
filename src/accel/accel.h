// Embree 3 wrapper: one BVH over every triangle mesh of the scene.
// Shadow rays come in batches (occluded_batch) because the many-light evaluators spend most
// of their time there and Embree's packet/stream queries amortise traversal setup.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "core/ray.h"
#include "core/vec.h"

typedef struct RTCDeviceTy* RTCDevice;
typedef struct RTCSceneTy* RTCScene;

namespace ml {

// A shadow ray in Embree's RTCRay layout, so that evaluators can fill a batch in place and
// hand it to Embree without a conversion pass. After occluded_packed(), tfar < 0 = blocked.
struct alignas(16) PackedRay {
  float org_x, org_y, org_z, tnear;
  float dir_x, dir_y, dir_z, time;
  float tfar;
  uint32_t mask, id, flags;
  void set(const Ray& r) {
    org_x = r.o.x; org_y = r.o.y; org_z = r.o.z; tnear = r.tmin;
    dir_x = r.d.x; dir_y = r.d.y; dir_z = r.d.z; time = 0.f;
    tfar = r.tmax; mask = ~0u; id = 0; flags = 0;
  }
  bool occluded() const { return tfar < 0.f; }
};

// One triangle mesh as the BVH sees it: positions and 3 indices per triangle (the scene's
// meshes, by reference; Hit::mesh is the index into the list given to Accel).
struct AccelMesh {
  std::span<const Vec3> positions;
  std::span<const uint32_t> indices;
};

class Accel {
 public:
  explicit Accel(std::span<const AccelMesh> meshes);
  ~Accel();
  Accel(const Accel&) = delete;
  Accel& operator=(const Accel&) = delete;

  bool intersect(const Ray& ray, Hit& hit) const;
  bool occluded(const Ray& ray) const;
  // out[i] = 1 when rays[i] is blocked between tmin and tmax.
  void occluded_batch(std::span<const Ray> rays, std::span<uint8_t> out) const;
  // In place: afterwards rays[i].occluded() tells.
  void occluded_packed(std::span<PackedRay> rays) const;

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
};

}  // namespace ml
