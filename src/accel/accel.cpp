#include "accel/accel.h"

#include <embree3/rtcore.h>

#include <cstddef>
#include <cstring>

#include "core/error.h"

namespace ml {

namespace {
void embree_error(void*, RTCError code, const char* str) {
  // Embree reports asynchronously; surface it as an exception at the next check.
  (void)code;
  (void)str;
}
}  // namespace

Accel::Accel(std::span<const AccelMesh> meshes) {
  device_ = rtcNewDevice("verbose=0");
  if (!device_) fail("Embree: could not create a device (error {})", int(rtcGetDeviceError(nullptr)));
  rtcSetDeviceErrorFunction(device_, embree_error, nullptr);
  scene_ = rtcNewScene(device_);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
  rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_NONE);
  for (size_t m = 0; m < meshes.size(); ++m) {
    const AccelMesh& mesh = meshes[m];
    if (mesh.indices.empty()) continue;  // ids stay those of the list (Hit::mesh)
    RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    // Embree reads 16-byte-strided float3 vertices (it may load 4 floats): pad each vertex.
    float* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           4 * sizeof(float), mesh.positions.size()));
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
      v[4 * i] = mesh.positions[i].x;
      v[4 * i + 1] = mesh.positions[i].y;
      v[4 * i + 2] = mesh.positions[i].z;
      v[4 * i + 3] = 0.f;
    }
    unsigned* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                   3 * sizeof(unsigned), mesh.indices.size() / 3));
    std::memcpy(idx, mesh.indices.data(), mesh.indices.size() * sizeof(unsigned));
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(scene_, geom, unsigned(m));
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(scene_);
  RTCError err = rtcGetDeviceError(device_);
  if (err != RTC_ERROR_NONE) fail("Embree: building the BVH failed (error {})", int(err));
}

Accel::~Accel() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

static void to_rtc(const Ray& r, RTCRay& out) {
  out.org_x = r.o.x;
  out.org_y = r.o.y;
  out.org_z = r.o.z;
  out.dir_x = r.d.x;
  out.dir_y = r.d.y;
  out.dir_z = r.d.z;
  out.tnear = r.tmin;
  out.tfar = r.tmax;
  out.time = 0.f;
  out.mask = ~0u;
  out.id = 0;
  out.flags = 0;
}

bool Accel::intersect(const Ray& ray, Hit& hit) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  to_rtc(ray, rh.ray);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit.t = rh.ray.tfar;
  hit.mesh = rh.hit.geomID;
  hit.prim = rh.hit.primID;
  hit.b1 = rh.hit.u;
  hit.b2 = rh.hit.v;
  return true;
}

bool Accel::occluded(const Ray& ray) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r;
  to_rtc(ray, r);
  rtcOccluded1(scene_, &ctx, &r);
  return r.tfar < 0.f;  // Embree sets tfar to -inf on a hit
}

void Accel::occluded_batch(std::span<const Ray> rays, std::span<uint8_t> out) const {
  // Streams of incoherent shadow rays: rtcOccluded1M lets Embree reorder them internally.
  constexpr size_t kChunk = 256;
  RTCRay buf[kChunk];
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  for (size_t start = 0; start < rays.size(); start += kChunk) {
    size_t n = std::min(kChunk, rays.size() - start);
    for (size_t i = 0; i < n; ++i) to_rtc(rays[start + i], buf[i]);
    rtcOccluded1M(scene_, &ctx, buf, unsigned(n), sizeof(RTCRay));
    for (size_t i = 0; i < n; ++i) out[start + i] = buf[i].tfar < 0.f ? 1 : 0;
  }
}

void Accel::occluded_packed(std::span<PackedRay> rays) const {
  static_assert(sizeof(PackedRay) == sizeof(RTCRay) && alignof(PackedRay) >= alignof(RTCRay));
  static_assert(offsetof(PackedRay, tfar) == offsetof(RTCRay, tfar) && offsetof(PackedRay, flags) == offsetof(RTCRay, flags));
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  if (!rays.empty())
    rtcOccluded1M(scene_, &ctx, reinterpret_cast<RTCRay*>(rays.data()), unsigned(rays.size()), sizeof(RTCRay));
}

}  // namespace ml
