// Direct light at a surface point by next-event estimation: one light sample (light chosen
// by power) and one BSDF sample, combined by multiple importance sampling (balance
// heuristic). Used by many-light methods that leave direct light to NEE (§4.1 option (a)).
#pragma once
#include "core/sampler.h"
#include "render/stats.h"
#include "scene/scene.h"

namespace ml {

// The light-sampling half of next-event estimation: light `light` (chosen with probability
// `pmf` by any light sampler), one point on it from `u`, its shadow ray, and the balance-
// heuristic weight against BSDF sampling. Shared by the path tracer and estimate_direct().
// wo must lie on the same side of both normals (the callers check it once per vertex); a light
// direction that does not is zero (no shading-normal leaks).
RGB sample_light_mis(const Scene& scene, const SurfaceInteraction& si, const Vec3& wo, const BSDFContext& ctx, int light,
                     float pmf, Vec2 u, LocalCounts& counts);

RGB estimate_direct(const Scene& scene, const SurfaceInteraction& si, const Vec3& wo, const BSDFContext& ctx,
                    Sampler& sampler, LocalCounts& counts);

}  // namespace ml
