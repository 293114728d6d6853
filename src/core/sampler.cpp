#include "core/sampler.h"

#include <array>

#include "core/error.h"

namespace ml {

SamplerKind parse_sampler_kind(const std::string& name, const std::string& where) {
  if (name == "independent") return SamplerKind::Independent;
  if (name == "sobol") return SamplerKind::Sobol;
  fail("{}: unknown sampler '{}' (known: independent, sobol)", where, name);
}

const char* sampler_kind_name(SamplerKind kind) { return kind == SamplerKind::Sobol ? "sobol" : "independent"; }

namespace qmc {
namespace {

inline uint32_t reverse_bits(uint32_t v) {
  v = __builtin_bswap32(v);
  v = ((v >> 4) & 0x0f0f0f0fu) | ((v & 0x0f0f0f0fu) << 4);
  v = ((v >> 2) & 0x33333333u) | ((v & 0x33333333u) << 2);
  return ((v >> 1) & 0x55555555u) | ((v & 0x55555555u) << 1);
}

// Burley 2020 §3: on a bit-reversed value, a Laine-Karras style hash in which every step
// only carries information from lower to higher bits; in the unreversed value digit j is then
// flipped by a hash of digits 0..j-1 only, which is Owen scrambling (nested uniform).
inline uint32_t lk_hash(uint32_t x, uint32_t seed) {
  x ^= x * 0x3d20adeau;
  x += seed;
  x *= (seed >> 16) | 1u;
  x ^= x * 0x05526c56u;
  x ^= x * 0x53a22864u;
  return x;
}

// The second Sobol' dimension (primitive polynomial x + 1: direction numbers v_k = v_{k-1} ^
// (v_{k-1} >> 1), the Pascal matrix mod 2), a byte of the index at a time; the first
// dimension is the bit reversal of the index.
struct SobolDim1Tables {
  std::array<std::array<uint32_t, 256>, 4> t{};
  SobolDim1Tables() {
    uint32_t v[32];
    v[0] = 0x80000000u;
    for (int k = 1; k < 32; ++k) v[k] = v[k - 1] ^ (v[k - 1] >> 1);
    for (int b = 0; b < 4; ++b)
      for (uint32_t byte = 0; byte < 256; ++byte) {
        uint32_t x = 0;
        for (int k = 0; k < 8; ++k)
          if (byte & (1u << k)) x ^= v[8 * b + k];
        t[size_t(b)][byte] = x;
      }
  }
};
const SobolDim1Tables kSobolDim1;

inline uint32_t sobol_dim1(uint32_t i) {
  const auto& t = kSobolDim1.t;
  return t[0][i & 255u] ^ t[1][(i >> 8) & 255u] ^ t[2][(i >> 16) & 255u] ^ t[3][i >> 24];
}

inline float to_unit_float(uint32_t x) { return float(x >> 8) * 0x1p-24f; }

// Nested uniform scramble of the index (Burley 2020 §4): each index bit flipped by a hash of
// the bits above it, so the first 2^k samples are an aligned block of 2^k of the sequence,
// itself a (0,k,2)-net (and 2^k consecutive van der Corput points).
inline uint32_t shuffle_index(uint32_t index, uint32_t seed) { return reverse_bits(lk_hash(reverse_bits(index), seed)); }

}  // namespace

float owen_1d(uint32_t index, uint64_t seed) {
  // Owen scrambling of the van der Corput point reverse(i) is reverse(lk_hash(i)).
  return to_unit_float(reverse_bits(lk_hash(shuffle_index(index, uint32_t(seed)), uint32_t(seed >> 32))));
}

Vec2 sobol_2d(uint32_t index, uint64_t seed) {
  const uint32_t i = shuffle_index(index, uint32_t(seed));
  const uint32_t y = sobol_dim1(i);
  const uint32_t s2 = uint32_t(mix_bits(seed));
  return {to_unit_float(reverse_bits(lk_hash(i, uint32_t(seed >> 32)))),
          to_unit_float(reverse_bits(lk_hash(reverse_bits(y), s2)))};
}

}  // namespace qmc
}  // namespace ml
