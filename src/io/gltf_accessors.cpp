// glTF accessors, checked (gltf_accessors.h).
#include "io/gltf_accessors.h"

#include <cmath>
#include <cstring>

#include "core/error.h"

namespace ml::gltf {

namespace {

constexpr uint64_t kMaxElements = uint64_t(1) << 28;

int component_size(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

// The bytes of element i of a checked accessor.
struct View {
  const unsigned char* base = nullptr;
  uint64_t stride = 0, count = 0;
  int component_type = 0;
  const unsigned char* at(uint64_t i) const { return base + i * stride; }
};

View view(const tinygltf::Model& m, int index, int components, const std::string& file, const char* what) {
  auto bad = [&](const std::string& msg) -> View { fail("{}: accessor {} ({}): {}", file, index, what, msg); };
  if (index < 0 || size_t(index) >= m.accessors.size()) return bad("no such accessor");
  const tinygltf::Accessor& a = m.accessors[size_t(index)];
  if (a.sparse.isSparse) return bad("sparse accessors are not supported");
  int n = a.type == TINYGLTF_TYPE_SCALAR ? 1 : a.type == TINYGLTF_TYPE_VEC2 ? 2 : a.type == TINYGLTF_TYPE_VEC3 ? 3
                                                                                                               : a.type == TINYGLTF_TYPE_VEC4 ? 4 : 0;
  if (n != components) return bad(fmt::format("expected {} components per element", components));
  int cs = component_size(a.componentType);
  if (cs == 0) return bad(fmt::format("unknown component type {}", a.componentType));
  if (a.count > kMaxElements) return bad(fmt::format("{} elements is too many", a.count));
  if (a.bufferView < 0 || size_t(a.bufferView) >= m.bufferViews.size()) return bad("no buffer view");
  const tinygltf::BufferView& bv = m.bufferViews[size_t(a.bufferView)];
  if (bv.buffer < 0 || size_t(bv.buffer) >= m.buffers.size()) return bad("its buffer view names no buffer");
  const std::vector<unsigned char>& data = m.buffers[size_t(bv.buffer)].data;
  uint64_t elem = uint64_t(cs) * uint64_t(n);
  uint64_t stride = bv.byteStride ? uint64_t(bv.byteStride) : elem;
  if (stride < elem) return bad(fmt::format("byteStride {} is smaller than an element ({} bytes)", stride, elem));
  if (stride > 252) return bad(fmt::format("byteStride {} exceeds glTF's maximum of 252", stride));
  if (uint64_t(bv.byteOffset) > data.size() || uint64_t(bv.byteLength) > data.size() - uint64_t(bv.byteOffset))
    return bad(fmt::format("its buffer view (offset {}, length {}) exceeds the buffer ({} bytes)", bv.byteOffset,
                           bv.byteLength, data.size()));
  uint64_t need = a.count == 0 ? 0 : uint64_t(a.byteOffset) + (uint64_t(a.count) - 1) * stride + elem;
  if (need > bv.byteLength)
    return bad(fmt::format("{} elements from offset {} need {} bytes; the buffer view has {}", a.count, a.byteOffset,
                           need, bv.byteLength));
  if (cs > 1 && ((uint64_t(bv.byteOffset) + a.byteOffset) % uint64_t(cs) != 0 || stride % uint64_t(cs) != 0))
    return bad("misaligned data");
  View v;
  v.base = data.data() + bv.byteOffset + a.byteOffset;
  v.stride = stride;
  v.count = a.count;
  v.component_type = a.componentType;
  return v;
}

float read_float(const unsigned char* p) {
  float f;
  std::memcpy(&f, p, 4);
  return f;
}

}  // namespace

std::vector<Vec3> read_vec3(const tinygltf::Model& m, int accessor, const std::string& file, const char* what) {
  View v = view(m, accessor, 3, file, what);
  if (v.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT) fail("{}: accessor {} ({}): must be float", file, accessor, what);
  std::vector<Vec3> out(v.count);
  for (uint64_t i = 0; i < v.count; ++i) {
    const unsigned char* p = v.at(i);
    out[i] = Vec3(read_float(p), read_float(p + 4), read_float(p + 8));
  }
  return out;
}

std::vector<Vec2> read_vec2(const tinygltf::Model& m, int accessor, const std::string& file, const char* what) {
  View v = view(m, accessor, 2, file, what);
  const tinygltf::Accessor& a = m.accessors[size_t(accessor)];
  std::vector<Vec2> out(v.count);
  for (uint64_t i = 0; i < v.count; ++i) {
    const unsigned char* p = v.at(i);
    switch (v.component_type) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: out[i] = Vec2(read_float(p), read_float(p + 4)); break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        if (!a.normalized) fail("{}: accessor {} ({}): unsigned bytes must be normalized", file, accessor, what);
        out[i] = Vec2(float(p[0]) / 255.f, float(p[1]) / 255.f);
        break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        if (!a.normalized) fail("{}: accessor {} ({}): unsigned shorts must be normalized", file, accessor, what);
        uint16_t s[2];
        std::memcpy(s, p, 4);
        out[i] = Vec2(float(s[0]) / 65535.f, float(s[1]) / 65535.f);
        break;
      }
      default: fail("{}: accessor {} ({}): component type {} is not allowed", file, accessor, what, v.component_type);
    }
  }
  return out;
}

std::vector<uint32_t> read_indices(const tinygltf::Model& m, int accessor, size_t vertices, const std::string& file) {
  View v = view(m, accessor, 1, file, "indices");
  std::vector<uint32_t> out(v.count);
  for (uint64_t i = 0; i < v.count; ++i) {
    const unsigned char* p = v.at(i);
    uint32_t x;
    switch (v.component_type) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: x = p[0]; break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t s;
        std::memcpy(&s, p, 2);
        x = s;
        break;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: std::memcpy(&x, p, 4); break;
      default: fail("{}: accessor {} (indices): component type {} is not an unsigned integer", file, accessor, v.component_type);
    }
    if (x >= vertices) fail("{}: accessor {} (indices): index {} is out of range ({} vertices)", file, accessor, x, vertices);
    out[i] = x;
  }
  return out;
}

}  // namespace ml::gltf
