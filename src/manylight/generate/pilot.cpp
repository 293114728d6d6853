#include "manylight/generate/pilot.h"

#include <algorithm>
#include <cmath>

#include "core/sampler.h"
#include "manylight/kernel/point_vpl.h"

namespace ml {

namespace {

struct Grid {
  int nx, ny;
};
Grid pilot_grid(const Scene& scene, int count) {
  const int w = std::max(1, scene.film.width), h = std::max(1, scene.film.height);
  const int nx = std::max(1, int(std::lround(std::sqrt(double(count) * w / h))));
  return Grid{nx, std::max(1, (count + nx - 1) / nx)};
}

}  // namespace

int pilot_camera_rays(const Scene& scene, int count) {
  const Grid g = pilot_grid(scene, count);
  return g.nx * g.ny;
}

std::vector<PilotReceiver> trace_pilot_receivers(const Scene& scene, int count, uint64_t seed, int max_depth,
                                                 uint64_t& rays) {
  const int w = std::max(1, scene.film.width), h = std::max(1, scene.film.height);
  const auto [nx, ny] = pilot_grid(scene, count);
  const float weight = 1.f / float(nx * ny);
  std::vector<PilotReceiver> out;
  for (int k = 0; k < nx * ny; ++k) {
    Sampler sampler(hash_combine(seed, 0x9170ULL), uint64_t(k));
    const Vec2 j = sampler.next_2d();
    const Vec2 film((float(k % nx) + j.x) * float(w) / float(nx), (float(k / nx) + j.y) * float(h) / float(ny));
    Ray ray = scene.camera.generate_ray(film, sampler.next_2d());
    RGB beta(1.f);
    // Through delta bounces (mirrors, glass) to the first non-delta surface, as the receiver
    // pass does; a few at most.
    for (int depth = 1; depth <= 8; ++depth) {
      SurfaceInteraction si;
      ++rays;
      if (!scene.intersect(ray, si)) break;
      if (max_depth >= 0 && depth >= max_depth) break;
      if (!si.same_side_of_both_normals(-ray.d)) break;
      Receiver r{si, si.to_local(-ray.d), BSDFContext{si.uv, TransportMode::Radiance}};
      if (si.bsdf->has_non_delta()) {
        if (max_depth >= 0) r.max_vpl_depth = uint32_t(std::max(0, max_depth - depth - 1));
        prepare_receiver(r);
        out.push_back(PilotReceiver{r, beta.luminance() * weight});
        break;
      }
      float u_lobe = sampler.next_1d();
      BSDFSample bs = si.bsdf->sample(r.ctx, r.wo, u_lobe, sampler.next_2d());
      if (!bs.valid()) break;
      const Vec3 wi = si.to_world(bs.wi);
      if (!si.same_side_of_both_normals(wi)) break;
      beta *= bs.weight;
      ray = si.spawn(wi);
    }
  }
  return out;
}

float pilot_contribution(const Scene& scene, std::span<const PilotReceiver> receivers, const VPL& vpl,
                         uint64_t& rays, float g_bound) {
  const PointVPLKernel kernel(g_bound, kInfinity);
  double sum = 0;
  for (const PilotReceiver& p : receivers) {
    KernelEval e = kernel.eval(scene, p.r, vpl);
    if (!e.valid()) continue;
    ++rays;
    if (!scene.occluded(e.shadow)) sum += double(p.weight) * e.value.luminance();
  }
  return float(sum);
}

}  // namespace ml
