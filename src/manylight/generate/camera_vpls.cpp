#include "manylight/generate/camera_vpls.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <span>

#include <fmt/format.h>

#include "core/error.h"
#include "core/parallel.h"
#include "core/sampler.h"
#include "manylight/generate/pilot.h"
#include "manylight/generate/random_walk.h"

namespace ml {

namespace {

// A first-bounce VPL and the light point that lights it: what both densities need.
struct FirstBounce {
  size_t vpl;  // index into the set
  Vec3 y, n_emit;
  int light;
  bool camera;  // made by the camera technique (its flux holds F / p(y), else the walk's beta)
};

bool weighs_paths(const Light& light) { return light.pdf_le_dir(Vec3(0, 0, 1), Vec3(0, 0, 1)).has_value(); }

// p_L(z | y): the density of the light path's first hit being z, per unit area at z.
float light_density(const Scene& scene, const FirstBounce& b, const VPL& v) {
  const Vec3 d = v.p - b.y;
  const float dist2 = length_squared(d);
  if (!(dist2 > 0.f)) return 0.f;
  const Vec3 w = d / std::sqrt(dist2);
  const float p_dir = scene.lights[size_t(b.light)]->pdf_le_dir(b.n_emit, w).value_or(0.f);
  return p_dir * std::abs(dot(v.geometric_normal(), w)) / dist2;
}

// N_C p_C(z) = sum_k p_bsdf(x1_k -> z) |cos_z| / d^2 V(x1_k, z), with the tests the camera
// technique makes when it samples z from x1_k (so that this is the density it has).
double camera_density_sum(const Scene& scene, std::span<const PilotReceiver> x1, const VPL& v, uint64_t& rays) {
  double sum = 0;
  const Vec3 ng = v.geometric_normal();
  for (const PilotReceiver& c : x1) {
    const Vec3 d = v.p - c.r.si.p;
    const float dist2 = length_squared(d);
    if (!(dist2 > 0.f)) continue;
    const Vec3 w = d / std::sqrt(dist2);
    if (!c.r.si.same_side_of_both_normals(w) || !v.emits_toward(-w)) continue;
    const float pdf = c.r.si.bsdf->pdf(c.r.ctx, c.r.wo, c.r.si.to_local(w));
    if (!(pdf > 0.f)) continue;
    ++rays;
    if (scene.occluded(receiver_shadow_ray(c.r, v.p))) continue;
    sum += double(pdf) * std::abs(dot(ng, w)) / dist2;
  }
  return sum;
}

}  // namespace

VPLSet generate_camera_vpls(const Scene& scene, const CameraVPLOptions& opt, const GenerateContext& ctx,
                            uint64_t& rays, CameraVPLStats& stats) {
  stats = CameraVPLStats{};
  VPLSet set;
  if (scene.lights.empty()) return set;
  const uint64_t seed = pass_seed(ctx);
  const bool first_bounce = ctx.max_depth < 0 || ctx.max_depth >= 3;  // a VPL at vertex 1: paths of 3 segments

  // Light paths, whole, until the target (as the random walk), each first-bounce VPL with its origin.
  RandomWalkOptions walk = walk_for_pass(ctx, opt.rr_depth);
  std::vector<FirstBounce> bounces;
  uint64_t first = 0;
  for (size_t batch = 1024; set.vpls.size() < opt.light_vpls;) {
    LightPathBatch b = trace_light_paths(scene, walk, first, batch);
    rays += b.rays;
    for (size_t path = 0, begin = 0; path < b.path_end.size() && set.vpls.size() < opt.light_vpls; ++path) {
      const LightPathOrigin& o = b.origins[path];
      for (size_t i = begin; i < b.path_end[path]; ++i) {
        if (b.vpls[i].depth == 1 && o.light >= 0 && weighs_paths(*scene.lights[size_t(o.light)]))
          bounces.push_back(FirstBounce{set.vpls.size(), o.p, o.n, o.light, false});
        set.vpls.push_back(b.vpls[i]);
      }
      begin = b.path_end[path];
      ++stats.light_paths;
    }
    first += batch;
    if (first > (uint64_t(1) << 34)) fail("VPL generation: lights emit no usable paths");
    if (set.vpls.empty() && first > 1000000) break;  // nothing is ever hit
    batch = std::min<size_t>(batch * 2, 1 << 16);
  }
  stats.light_vpls = set.vpls.size();
  const double n_light = double(std::max<uint64_t>(stats.light_paths, 1));

  // Camera sub-paths: x1 (the pilot receivers), a BSDF sample to z, a connection to a light.
  const int n_camera = pilot_camera_rays(scene, opt.camera_paths);
  stats.camera_rays = uint64_t(n_camera);
  const std::vector<PilotReceiver> x1 =
      trace_pilot_receivers(scene, opt.camera_paths, hash_combine(seed, 0xca11ULL), ctx.max_depth, rays);
  struct Candidate {
    bool valid = false;
    VPL v;
    FirstBounce b{};
    uint64_t rays = 0;
  };
  std::vector<Candidate> cand(first_bounce ? x1.size() : 0);
  parallel_for(cand.size(), 16, [&](size_t k0, size_t k1) {
    for (size_t k = k0; k < k1; ++k) {
      Candidate& c = cand[k];
      const Receiver& r = x1[k].r;
      Sampler sampler(hash_combine(seed, 0xca12ULL), k);
      const float u_lobe = sampler.next_1d();
      const BSDFSample bs = r.si.bsdf->sample(r.ctx, r.wo, u_lobe, sampler.next_2d());
      if (!bs.valid() || (bs.lobe & kLobeSpecular)) continue;  // p_C covers the non-delta lobes only
      const Vec3 w = r.si.to_world(bs.wi);
      if (!r.si.same_side_of_both_normals(w)) continue;
      SurfaceInteraction z;
      ++c.rays;
      if (!scene.intersect(r.si.spawn(w), z) || !z.bsdf->has_non_delta()) continue;
      VPL v;
      v.p = z.p;
      v.n_oct = encode_octahedral(z.ns());
      v.ng_oct = encode_octahedral(dot(z.ng, z.ns()) >= 0.f ? z.ng : -z.ng);
      if (!v.emits_toward(-w)) continue;  // the test camera_density_sum makes
      float pmf = 0.f;
      const int l = scene.light_sampler().sample(sampler.next_1d(), &pmf);
      if (l < 0 || !(pmf > 0.f) || !weighs_paths(*scene.lights[size_t(l)])) continue;
      const LightSampleLi ls = scene.lights[size_t(l)]->sample_li(z.p, sampler.next_2d());
      if (!ls.valid() || !std::isfinite(ls.dist) || !z.same_side_of_both_normals(ls.wi)) continue;
      ++c.rays;
      if (scene.occluded(z.spawn_to(ls.p))) continue;
      v.wi_oct = encode_octahedral(ls.wi);
      // F / p(y): the light arriving at z per unit area there (|cos_z| turns dω into dA). The
      // light paths weigh emission with the cosine at the emitting (shading) normal (sample_le),
      // sample_li's density has the geometric one: the same integrand for both techniques.
      const float cos_emit = ls.ns == Vec3(0.f) || ls.n == Vec3(0.f)
                                 ? 1.f
                                 : std::max(dot(ls.ns, -ls.wi), 0.f) / std::abs(dot(ls.n, ls.wi));
      v.flux = ls.L * (cos_emit * std::abs(dot(v.geometric_normal(), ls.wi)) / (ls.pdf * pmf));
      if (!v.flux.is_finite() || v.flux.is_black()) continue;
      v.uv = z.uv;
      v.set_index_type(uint32_t(scene.meshes[z.mesh].bsdf), VPLType::Surface);
      v.depth = 1;
      c.valid = true;
      c.v = v;
      c.b = FirstBounce{0, ls.p, ls.ns, l, true};
    }
  });
  for (Candidate& c : cand) {
    rays += c.rays;
    if (!c.valid) continue;
    c.b.vpl = set.vpls.size();
    bounces.push_back(c.b);
    set.vpls.push_back(c.v);
    ++stats.camera_vpls;
  }

  // The balance heuristic over both densities for every first-bounce VPL (parallel: the camera
  // density costs one shadow ray per camera sub-path).
  std::vector<RGB> weighted(bounces.size());
  std::atomic<uint64_t> density_rays{0};
  parallel_for(bounces.size(), 8, [&](size_t i0, size_t i1) {
    uint64_t local = 0;
    for (size_t i = i0; i < i1; ++i) {
      const FirstBounce& b = bounces[i];
      const VPL& v = set.vpls[b.vpl];
      const double p_l = light_density(scene, b, v);
      const double n_p_c = camera_density_sum(scene, x1, v, local);
      const double denom = n_light * p_l + n_p_c;
      // camera: F/p(y) / (N_L p_L + N_C p_C); light: beta p_L / (N_L p_L + N_C p_C), where beta
      // = F / (p(y) p_L). A denominator of 0 cannot occur for a VPL that was made.
      const double scale = denom > 0 ? (b.camera ? 1.0 : p_l) / denom : 0.0;
      weighted[i] = v.flux * float(scale);
    }
    density_rays.fetch_add(local, std::memory_order_relaxed);
  });
  stats.density_rays = density_rays.load();
  rays += stats.density_rays;
  std::vector<bool> first_bounce_vpl(set.vpls.size(), false);
  double camera_flux = 0, all_flux = 0;
  for (size_t i = 0; i < bounces.size(); ++i) {
    set.vpls[bounces[i].vpl].flux = weighted[i];
    first_bounce_vpl[bounces[i].vpl] = true;
    all_flux += weighted[i].luminance();
    if (bounces[i].camera) camera_flux += weighted[i].luminance();
  }
  stats.camera_flux_share = all_flux > 0 ? camera_flux / all_flux : 0;
  // Every other light-path VPL: Eq. 6.
  for (size_t j = 0; j < stats.light_vpls; ++j)
    if (!first_bounce_vpl[j]) set.vpls[j].flux = set.vpls[j].flux / float(n_light);
  append_delta_light_vpls(scene, walk, set);
  set.light_paths = stats.light_paths;
  return set;
}

VPLSet CameraVPLGenerator::generate(const Scene& scene, const GenerateContext& ctx, uint64_t& rays) const {
  return generate_camera_vpls(scene, o_, ctx, rays, last_);
}

void CameraVPLGenerator::add_stats(RenderStats& stats) const {
  auto& v = stats.values;
  v["camera_vpls"] += double(last_.camera_vpls);
  v["camera_rays"] += double(last_.camera_rays);
  v["camera_light_vpls"] += double(last_.light_vpls);
  v["camera_density_rays"] += double(last_.density_rays);
  v["camera_flux_share"] = last_.camera_flux_share;
}

std::string CameraVPLGenerator::to_string() const {
  return fmt::format("VPLs from the camera and from the lights, MIS-weighted ({} camera sub-paths, {} light-path VPLs per pass)",
                     o_.camera_paths, o_.light_vpls);
}

std::vector<StageParam> camera_vpl_params() {
  const CameraVPLOptions d;
  return {{"vpls", std::to_string(d.light_vpls), "light-path VPLs per pass (whole paths are kept)"},
          {"camera", std::to_string(d.camera_paths), "camera sub-paths per pass, each at most one VPL"},
          {"rr_depth", std::to_string(d.rr_depth), "light-path vertex from which Russian roulette applies"}};
}

std::unique_ptr<VPLGenerator> create_camera_vpl_generator(const ParamSet& p) {
  CameraVPLOptions o;
  const int vpls = p.get_int("vpls", int(o.light_vpls));
  if (vpls <= 0 || vpls > (1 << 26)) fail("{}: parameter 'vpls' must be in [1, 2^26], not {}", p.origin("vpls"), vpls);
  o.light_vpls = size_t(vpls);
  o.camera_paths = get_count_param(p, "camera", o.camera_paths, 1);
  if (o.camera_paths > (1 << 20)) fail("{}: parameter 'camera' must be at most 2^20 (its density costs a shadow ray per camera sub-path for every first-bounce VPL)", p.origin("camera"));
  o.rr_depth = p.get_int("rr_depth", o.rr_depth);
  if (o.rr_depth < 0) fail("{}: parameter 'rr_depth' = {} must be at least 0", p.origin("rr_depth"), o.rr_depth);
  return std::make_unique<CameraVPLGenerator>(o);
}

}  // namespace ml
