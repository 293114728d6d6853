// Transmittance through participating media (§3: tau on every path segment), with hero-channel
// spectral MIS as in pbrt-v4 (VolPathIntegrator) and Mitsuba 3: distances are sampled with the
// majorant of one colour channel, the hero, chosen uniformly per path; every estimate carries the
// rescaled path probabilities r_u (unidirectional: distance sampling) and r_l (light sampling) of
// all three channels relative to the hero's, so that dividing by their channel average is the
// balance heuristic over channels (one-sample MIS) and over the two strategies.
//
//   sample_majorant:  free-flight sampling against the majorant (delta tracking's tentative
//                     collisions, Woodcock et al. 1965), a callback at each collision;
//   shadow_transmittance: the transmittance to a light through media and index-matched
//                     boundaries: exp(-sigma_t d) in closed form in homogeneous media, ratio tracking
//                     (Novak et al. 2014) with Russian roulette in heterogeneous ones.
#pragma once
#include <cmath>

#include "core/color.h"
#include "core/ray.h"
#include "core/sampler.h"
#include "render/stats.h"
#include "scene/media/medium.h"

namespace ml {

class Scene;
struct SurfaceInteraction;

inline RGB exp_neg(const RGB& sigma, float d) {
  return {std::exp(-sigma.r * d), std::exp(-sigma.g * d), std::exp(-sigma.b * d)};
}

// Samples tentative collisions along ray(t), t in [0, tmax) (ray.d unit), with the hero channel
// of the medium's majorant; at each it calls f(p, props, sigma_maj, T_maj) where T_maj is the
// majorant transmittance since the previous collision (or the start). f returns false to stop
// (then the result is RGB(1)). Returns the majorant transmittance from the last collision to tmax.
template <typename F>
RGB sample_majorant(const Medium& medium, const Ray& ray, float tmax, int hero, Sampler& sampler, F&& f) {
  MajorantSegment seg = medium.majorant(ray, 0.f, tmax);
  if (seg.empty()) return RGB(1.f);
  const RGB& sigma = seg.sigma_maj;
  if (!(sigma[hero] > 0.f)) return exp_neg(sigma, seg.t1 - seg.t0);
  float t = seg.t0;
  for (;;) {
    float dt = -std::log1p(-sampler.next_1d()) / sigma[hero];
    if (!(t + dt < seg.t1)) return exp_neg(sigma, seg.t1 - t);
    t += dt;
    RGB T_maj = exp_neg(sigma, dt);
    Vec3 p = ray.at(t);
    if (!f(p, medium.at(p), sigma, T_maj)) return RGB(1.f);
  }
}

// Transmittance estimate along a shadow segment with the MIS factors of its distances.
struct ShadowTransmittance {
  RGB T{1.f};            // zero when blocked
  RGB r_u{1.f}, r_l{1.f};  // multiply into the path's rescaled probabilities
};

// The transmittance of one medium segment ray(t), t in [0, tmax): closed form in homogeneous
// media, ratio tracking in heterogeneous ones. Accumulates into `out`.
void segment_transmittance(const Medium& medium, const Ray& ray, float tmax, int hero, Sampler& sampler,
                           ShadowTransmittance& out);

// Delta tracking's estimate of the same (the unidirectional estimator: 1 if the path passes
// the segment without a real collision, weighted by the majorant ratios); for the tests, which
// check both against exp(-integral of sigma_t).
RGB delta_tracking_transmittance(const Medium& medium, const Ray& ray, float tmax, int hero, Sampler& sampler);

// The medium a ray along d enters at a surface: the shape's exterior or interior (Mitsuba:
// exterior on the side the winding normal points to), or `current` where the shape is no
// medium transition.
int medium_after(const Scene& scene, const SurfaceInteraction& si, const Vec3& d, int current);

// The transmittance from ray.o to ray.o + ray.d * ray.tmax (ray.tmax infinite: to infinity),
// starting in `medium`, through index-matched boundaries; T is zero when a surface blocks it.
ShadowTransmittance shadow_transmittance(const Scene& scene, Ray ray, int medium, int hero, Sampler& sampler,
                                         LocalCounts& counts);

}  // namespace ml
