#include "render/transmittance.h"

#include "scene/scene.h"

namespace ml {

void segment_transmittance(const Medium& medium, const Ray& ray, float tmax, int hero, Sampler& sampler,
                           ShadowTransmittance& out) {
  if (medium.homogeneous()) {
    // Closed form: light sampling samples no distance here (r_l keeps its factor 1); the
    // unidirectional strategy it is weighed against would have crossed the segment with
    // probability T (delta tracking), except in a pure absorber, which it crosses in closed
    // form too (volume_path.cpp).
    const MediumProperties mp = medium.at(ray.o);
    RGB T = exp_neg(mp.sigma_t(), tmax);
    out.T *= T;
    if (!mp.sigma_s.is_black()) out.r_u *= T;
    return;
  }
  // Ratio tracking (pbrt-v4 VolPathIntegrator::SampleLd): each tentative collision weighs the
  // estimate by sigma_n / sigma_maj; Russian roulette once the MIS-weighted estimate is small.
  RGB T_end = sample_majorant(medium, ray, tmax, hero, sampler, [&](const Vec3&, const MediumProperties& mp,
                                                                   const RGB& sigma_maj, const RGB& T_maj) {
    RGB sigma_n = clamp(sigma_maj - mp.sigma_t(), 0.f, kInfinity);
    float pdf = T_maj[hero] * sigma_maj[hero];
    out.T *= T_maj * sigma_n / pdf;
    out.r_l *= T_maj * sigma_maj / pdf;
    out.r_u *= T_maj * sigma_n / pdf;
    RGB tr = out.T / (out.r_l + out.r_u).average();
    if (tr.max_component() < 0.05f) {
      if (sampler.next_1d() < 0.75f) out.T = RGB(0.f);
      else out.T = out.T / 0.25f;
    }
    return !out.T.is_black();
  });
  float h = T_end[hero];
  if (!(h > 0.f)) {
    out.T = RGB(0.f);
    return;
  }
  out.T *= T_end / h;
  out.r_l *= T_end / h;
  out.r_u *= T_end / h;
}

RGB delta_tracking_transmittance(const Medium& medium, const Ray& ray, float tmax, int hero, Sampler& sampler) {
  RGB beta(1.f);
  bool collided = false;
  RGB T_end = sample_majorant(medium, ray, tmax, hero, sampler, [&](const Vec3&, const MediumProperties& mp,
                                                                   const RGB& sigma_maj, const RGB& T_maj) {
    RGB sigma_n = clamp(sigma_maj - mp.sigma_t(), 0.f, kInfinity);
    float p_null = sigma_n[hero] / sigma_maj[hero];
    if (sampler.next_1d() >= p_null) {  // a real collision: the unidirectional path ends here
      collided = true;
      return false;
    }
    beta *= T_maj * sigma_n / (T_maj[hero] * sigma_n[hero]);
    return true;
  });
  if (collided) return RGB(0.f);
  return beta * T_end / T_end[hero];
}

int medium_after(const Scene& scene, const SurfaceInteraction& si, const Vec3& d, int current) {
  const TriangleMesh& m = scene.meshes[si.mesh];
  if (!m.medium_transition) return current;
  return dot(d, si.ng) > 0.f ? m.exterior : m.interior;
}

ShadowTransmittance shadow_transmittance(const Scene& scene, Ray ray, int medium, int hero, Sampler& sampler,
                                         LocalCounts& counts) {
  ShadowTransmittance out;
  const bool finite = std::isfinite(ray.tmax);
  const Vec3 target = finite ? ray.at(ray.tmax) : Vec3(0.f);
  constexpr int kMaxBoundaries = 256;  // a guard: crossing more boundaries than this is a scene error
  for (int crossing = 0; crossing < kMaxBoundaries; ++crossing) {
    SurfaceInteraction si;
    ++counts.shadow_rays;
    bool hit = scene.intersect_with_boundaries(ray, si);
    if (hit && !scene.meshes[si.mesh].index_matched) {
      out.T = RGB(0.f);
      return out;
    }
    if (medium >= 0) {
      float seg = hit ? si.t : ray.tmax;
      if (std::isinf(seg)) {  // to infinity through a medium: zero unless it is empty there
        MajorantSegment s = scene.media[size_t(medium)]->majorant(ray, 0.f, seg);
        if (!s.empty() && !s.sigma_maj.is_black()) {
          out.T = RGB(0.f);
          return out;
        }
      } else {
        segment_transmittance(*scene.media[size_t(medium)], ray, seg, hero, sampler, out);
      }
      if (out.T.is_black()) return out;
    }
    if (!hit) return out;
    medium = medium_after(scene, si, ray.d, medium);
    Ray next = si.spawn(ray.d);
    if (finite) {
      Vec3 to = target - next.o;
      float dist = dot(to, ray.d);
      if (!(dist > 0.f)) return out;
      next.tmax = dist;
    }
    ray = next;
  }
  out.T = RGB(0.f);
  return out;
}

}  // namespace ml
