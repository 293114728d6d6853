// PCG32 (O'Neill 2014), the generator pbrt and Mitsuba use: small state, independent streams,
// and O(log n) skip-ahead so that a pixel's samples do not depend on the thread that draws them.
#pragma once
#include <cstdint>

#include "core/vec.h"

namespace ml {

// 64-bit mix (splitmix64 finaliser) to derive independent seeds from (seed, pixel, pass).
inline uint64_t mix_bits(uint64_t v) {
  v ^= v >> 31;
  v *= 0x7fb5d329728ea185ULL;
  v ^= v >> 27;
  v *= 0x81dadef4bc2dd44dULL;
  v ^= v >> 33;
  return v;
}
inline uint64_t hash_combine(uint64_t a, uint64_t b) { return mix_bits(a ^ (mix_bits(b) + 0x9e3779b97f4a7c15ULL)); }

class PCG32 {
 public:
  PCG32() { seed(0x853c49e6748fea9bULL, 0xda3e39cb94b95bdbULL); }
  // PCG streams that share an initial state and differ only in their increment give strongly
  // correlated outputs (Vigna, "The wrong way to generate random numbers", 2018): pixel
  // samples and light paths indexed by the stream would not average down. The state is
  // therefore hashed from both numbers.
  PCG32(uint64_t seq_index, uint64_t seed_value) { seed(mix_bits(seed_value ^ mix_bits(seq_index + 0x632be59bd9b4e019ULL)), seq_index); }

  void seed(uint64_t init_state, uint64_t init_seq) {
    state_ = 0u;
    inc_ = (init_seq << 1u) | 1u;
    next_u32();
    state_ += init_state;
    next_u32();
  }
  uint32_t next_u32() {
    uint64_t old = state_;
    state_ = old * kMult + inc_;
    uint32_t xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = static_cast<uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((~rot + 1u) & 31));
  }
  // Uniform in [0, 1): 24 random mantissa bits, never returns 1.
  float next_float() { return static_cast<float>(next_u32() >> 8) * 0x1p-24f; }
  uint32_t next_bounded(uint32_t bound) {
    uint32_t threshold = (~bound + 1u) % bound;
    for (;;) {
      uint32_t r = next_u32();
      if (r >= threshold) return r % bound;
    }
  }
  void advance(int64_t idelta) {
    uint64_t cur_mult = kMult, cur_plus = inc_, acc_mult = 1u, acc_plus = 0u;
    uint64_t delta = static_cast<uint64_t>(idelta);
    while (delta > 0) {
      if (delta & 1) {
        acc_mult *= cur_mult;
        acc_plus = acc_plus * cur_mult + cur_plus;
      }
      cur_plus = (cur_mult + 1) * cur_plus;
      cur_mult *= cur_mult;
      delta /= 2;
    }
    state_ = acc_mult * state_ + acc_plus;
  }

 private:
  static constexpr uint64_t kMult = 0x5851f42d4c957f2dULL;
  uint64_t state_, inc_;
};

}  // namespace ml
