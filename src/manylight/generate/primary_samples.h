// A light path's random numbers as a state that can be perturbed (primary sample space,
// Kelemen et al. 2002): the walk (random_walk.h) consumes them in order through
// next_1d()/next_2d(); numbers past the stored ones are drawn fresh, as a path that goes
// further than its predecessor needs (those coordinates are uniform under the target, so a
// fresh number is a valid perturbation of one). Metropolis instant radiosity (§4.2.2) keeps
// one per chain state.
#pragma once
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "core/sampler.h"
#include "core/vec.h"

namespace ml {

class PrimarySamples {
 public:
  // `fresh`: where numbers past the stored ones come from (it must outlive the tracing).
  PrimarySamples(std::vector<float> u, Sampler& fresh) : u_(std::move(u)), fresh_(&fresh) {}

  float next_1d() {
    if (next_ == u_.size()) u_.push_back(fresh_->next_1d());
    return u_[next_++];
  }
  Vec2 next_2d() {
    const float a = next_1d();
    return {a, next_1d()};
  }
  // After tracing: only the consumed numbers are the state (the path does not depend on the
  // others, and the next proposal draws them anew).
  std::vector<float> consumed() && {
    u_.resize(next_);
    return std::move(u_);
  }

 private:
  std::vector<float> u_;
  size_t next_ = 0;
  Sampler* fresh_;
};

// Kelemen's small step: u ± s2 exp(-ln(s2/s1) ξ), wrapped into [0, 1); symmetric in u.
inline float kelemen_perturb(float u, Sampler& rng, float s1 = 1.f / 1024.f, float s2 = 1.f / 64.f) {
  const float sign = rng.next_1d() < 0.5f ? 1.f : -1.f;
  const float d = s2 * std::exp(-std::log(s2 / s1) * rng.next_1d());
  float v = u + sign * d;
  v -= std::floor(v);
  return v < 1.f ? v : 0.f;  // floor can round v = 1 - tiny up to 1
}

}  // namespace ml
