#include "render/regions.h"

#include "core/error.h"
#include "core/parallel.h"
#include "core/rng.h"
#include "core/sampling.h"

namespace ml {

Image classify_regions(const Scene& scene, const RegionOptions& opt) {
  if (!(opt.corner_radius > 0.f) || !(opt.corner_radius < 1e3f))
    fail("regions: corner radius {} must be positive (a fraction of the scene's bounding radius)", opt.corner_radius);
  if (opt.corner_rays < 1 || opt.corner_rays > 4096) fail("regions: corner rays {} must be in [1, 4096]", opt.corner_rays);
  if (!(opt.corner_fraction > 0.f && opt.corner_fraction <= 1.f))
    fail("regions: corner fraction {} must be in (0, 1]", opt.corner_fraction);
  const int w = scene.film.width, h = scene.film.height;
  Image out(w, h);
  const float reach = opt.corner_radius * scene.bounding_radius();
  parallel_for(size_t(h), 1, [&](size_t y0, size_t y1) {
    for (size_t y = y0; y < y1; ++y)
      for (int x = 0; x < w; ++x) {
        Ray ray = scene.camera.generate_ray(Vec2(float(x) + 0.5f, float(y) + 0.5f), Vec2(0.5f, 0.5f));
        SurfaceInteraction si;
        if (!scene.intersect(ray, si)) continue;
        RGB& px = out.at(x, int(y));
        px.b = 1.f;
        const BSDF& bsdf = *si.bsdf;
        if (bsdf.has_non_delta() && !bsdf.is_lambertian()) px.g = 1.f;
        // Short rays on the side the camera sees.
        const Vec3 n = dot(si.ng, ray.d) < 0.f ? si.ng : -si.ng;
        const Frame f = Frame::from_normal(n);
        PCG32 rng(uint64_t(y) * uint64_t(w) + uint64_t(x), 0xc0ffeeULL);
        int hits = 0;
        for (int k = 0; k < opt.corner_rays; ++k) {
          Vec3 d = f.to_world(square_to_cosine_hemisphere(Vec2(rng.next_float(), rng.next_float())));
          Ray r{offset_ray_origin(si.p, n), d, 0.f, reach};
          if (scene.occluded(r)) ++hits;
        }
        if (float(hits) >= opt.corner_fraction * float(opt.corner_rays)) px.r = 1.f;
      }
  });
  return out;
}

}  // namespace ml
