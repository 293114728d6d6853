#include "scene/media/grid_volume.h"

#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "core/error.h"
#include "core/file_read.h"

namespace ml {

GridVolume::GridVolume(int nx, int ny, int nz, int channels, std::vector<float> values,
                       const Transform& world_from_unit, bool cell_centred)
    : nx_(nx), ny_(ny), nz_(nz), channels_(channels), values_(std::move(values)) {
  if (nx < 1 || ny < 1 || nz < 1) fail("grid volume resolution {} x {} x {} must be positive", nx, ny, nz);
  if (channels != 1 && channels != 3) fail("grid volume has {} channels; 1 or 3 are supported", channels);
  if (values_.size() != size_t(nx) * size_t(ny) * size_t(nz) * size_t(channels))
    fail("grid volume has {} values for {} x {} x {} x {}", values_.size(), nx, ny, nz, channels);
  RGB sum(0.f);
  for (size_t i = 0; i < values_.size(); ++i) {
    float v = values_[i];
    if (!(v >= 0.f) || !std::isfinite(v)) fail("grid volume value {} at index {} must be finite and >= 0", v, i);
    int c = channels == 1 ? -1 : int(i % 3);
    for (int k = 0; k < 3; ++k)
      if (c < 0 || c == k) {
        max_[k] = std::max(max_[k], v);
        sum[k] += v;
      }
  }
  mean_ = sum / float(size_t(nx) * size_t(ny) * size_t(nz));
  place(world_from_unit, cell_centred);
}

void GridVolume::place(const Transform& world_from_unit, bool cell_centred) {
  world_from_unit_ = world_from_unit;
  unit_from_world_ = world_from_unit.inverse();
  cell_centred_ = cell_centred;
}

GridVolume GridVolume::read_vol(const std::string& path, AABB* file_box, int* channels_out) {
  std::string bytes = read_regular_file(path, kMaxBinaryBytes, "grid volume");
  constexpr size_t kHeader = 48;
  if (bytes.size() < kHeader || bytes.compare(0, 3, "VOL") != 0)
    fail("{}: not a Mitsuba .vol grid (no 'VOL' header)", path);
  if (uint8_t(bytes[3]) != 3) fail("{}: .vol version {} is not supported (3 is)", path, int(uint8_t(bytes[3])));
  auto i32 = [&](size_t off) {
    int32_t v;
    std::memcpy(&v, bytes.data() + off, 4);
    return v;
  };
  auto f32 = [&](size_t off) {
    float v;
    std::memcpy(&v, bytes.data() + off, 4);
    return v;
  };
  if (i32(4) != 1) fail("{}: .vol encoding {} is not supported (1 = float32 is)", path, i32(4));
  int nx = i32(8), ny = i32(12), nz = i32(16), ch = i32(20);
  if (nx < 1 || ny < 1 || nz < 1 || nx > 4096 || ny > 4096 || nz > 4096)
    fail("{}: .vol resolution {} x {} x {} must be 1 to 4096 per axis", path, nx, ny, nz);
  if (ch != 1 && ch != 3) fail("{}: .vol has {} channels; 1 or 3 are supported", path, ch);
  uint64_t count = uint64_t(nx) * uint64_t(ny) * uint64_t(nz) * uint64_t(ch);
  if (bytes.size() < kHeader + count * 4)
    fail("{}: .vol is truncated: {} values need {} bytes, the file has {}", path, count, kHeader + count * 4,
         bytes.size());
  AABB box;
  box.expand(Vec3(f32(24), f32(28), f32(32)));
  box.expand(Vec3(f32(36), f32(40), f32(44)));
  if (!(box.hi.x > box.lo.x && box.hi.y > box.lo.y && box.hi.z > box.lo.z) || !is_finite(box.lo) || !is_finite(box.hi))
    fail("{}: .vol bounding box is empty or not finite", path);
  std::vector<float> values(count);
  std::memcpy(values.data(), bytes.data() + kHeader, count * 4);
  if (file_box) *file_box = box;
  if (channels_out) *channels_out = ch;
  try {
    return GridVolume(nx, ny, nz, ch, std::move(values), Transform(), true);
  } catch (const Error& e) {
    fail("{}: {}", path, e.what());
  }
}

RGB GridVolume::lookup(const Vec3& p_world) const {
  Vec3 u = unit_from_world_.point(p_world);
  if (!(u.x >= 0.f && u.x <= 1.f && u.y >= 0.f && u.y <= 1.f && u.z >= 0.f && u.z <= 1.f)) return RGB(0.f);
  const int res[3] = {nx_, ny_, nz_};
  int i0[3], i1[3];
  float w[3];
  for (int a = 0; a < 3; ++a) {
    // Continuous sample coordinate: cell centres at (i + 0.5) / res, or corners at i / (res - 1).
    float x = cell_centred_ ? u[a] * float(res[a]) - 0.5f : u[a] * float(res[a] - 1);
    x = std::clamp(x, 0.f, float(res[a] - 1));
    i0[a] = std::min(int(x), res[a] - 1);
    i1[a] = std::min(i0[a] + 1, res[a] - 1);
    w[a] = x - float(i0[a]);
  }
  RGB out(0.f);
  for (int c = 0; c < channels_; ++c) {
    float v = 0.f;
    for (int k = 0; k < 8; ++k) {
      int x = (k & 1) ? i1[0] : i0[0], y = (k & 2) ? i1[1] : i0[1], z = (k & 4) ? i1[2] : i0[2];
      float wk = ((k & 1) ? w[0] : 1.f - w[0]) * ((k & 2) ? w[1] : 1.f - w[1]) * ((k & 4) ? w[2] : 1.f - w[2]);
      v += wk * voxel(x, y, z, c);
    }
    if (channels_ == 1) return RGB(v);
    out[c] = v;
  }
  return out;
}

bool GridVolume::clip(const Vec3& o_world, const Vec3& d_world, float* t0, float* t1) const {
  // The transform is affine: the ray parameter is the same in unit space.
  Vec3 o = unit_from_world_.point(o_world), d = unit_from_world_.vector(d_world);
  float lo = *t0, hi = *t1;
  for (int a = 0; a < 3; ++a) {
    float inv = 1.f / d[a];
    float ta = (0.f - o[a]) * inv, tb = (1.f - o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    if (std::isnan(ta) || std::isnan(tb)) {  // parallel to the slab
      if (o[a] < 0.f || o[a] > 1.f) return false;
      continue;
    }
    lo = std::max(lo, ta);
    hi = std::min(hi, tb);
  }
  *t0 = lo;
  *t1 = hi;
  return hi > lo;
}

std::string GridVolume::to_string() const {
  return fmt::format("grid {} x {} x {} x {} (max {}, mean {})", nx_, ny_, nz_, channels_, max_.max_component(),
                     mean_.average());
}

}  // namespace ml
