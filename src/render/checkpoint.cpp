#include "render/checkpoint.h"

#include <bit>
#include <cmath>
#include <cstring>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/file_read.h"

namespace ml {

namespace {

constexpr char kMagic[8] = {'M', 'L', 'C', 'K', 'P', 'T', '0', '1'};
constexpr size_t kHeader = 8 + 8 + 4 + 4 + 8 + 4 + 4;
constexpr size_t kPixel = 3 * 8 + 4;
static_assert(std::endian::native == std::endian::little, "checkpoints are written in the machine's order");

template <class T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T>
T get(const std::string& in, size_t& at) {
  T v;
  std::memcpy(&v, in.data() + at, sizeof v);
  at += sizeof v;
  return v;
}

}  // namespace

uint64_t fingerprint_of(const std::string& text) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

void write_checkpoint(const std::string& path, const Checkpoint& c) {
  std::string out;
  out.reserve(kHeader + c.pixels.size() * kPixel);
  out.append(kMagic, 8);
  put(out, c.fingerprint);
  put(out, int32_t(c.passes));
  put(out, int32_t(c.spp));
  put(out, c.seconds);
  put(out, int32_t(c.width));
  put(out, int32_t(c.height));
  for (const Film::Pixel& p : c.pixels) {
    put(out, p.r);
    put(out, p.g);
    put(out, p.b);
    put(out, p.n);
  }
  AtomicFile f(path);
  f.write(out.data(), out.size());
  f.commit();
}

Checkpoint read_checkpoint(const std::string& path) {
  const std::string in = read_regular_file(path, kMaxBinaryBytes, "checkpoint");
  if (in.size() < kHeader || std::memcmp(in.data(), kMagic, 8) != 0)
    fail("checkpoint '{}' is not a manylight checkpoint", path);
  size_t at = 8;
  Checkpoint c;
  c.fingerprint = get<uint64_t>(in, at);
  c.passes = get<int32_t>(in, at);
  c.spp = get<int32_t>(in, at);
  c.seconds = get<double>(in, at);
  c.width = get<int32_t>(in, at);
  c.height = get<int32_t>(in, at);
  if (c.passes < 0 || c.spp < 0 || !std::isfinite(c.seconds) || c.seconds < 0 || c.width <= 0 || c.height <= 0 ||
      int64_t(c.width) * c.height > (int64_t(1) << 26))
    fail("checkpoint '{}' is damaged (passes {}, spp {}, {} x {})", path, c.passes, c.spp, c.width, c.height);
  const size_t n = size_t(c.width) * size_t(c.height);
  if (in.size() != kHeader + n * kPixel)
    fail("checkpoint '{}' is cut short or too long: {} bytes, {} expected for {} x {}", path, in.size(),
         kHeader + n * kPixel, c.width, c.height);
  c.pixels.resize(n);
  for (Film::Pixel& p : c.pixels) {
    p.r = get<double>(in, at);
    p.g = get<double>(in, at);
    p.b = get<double>(in, at);
    p.n = get<uint32_t>(in, at);
  }
  return c;
}

}  // namespace ml
