#include "integrators/instant_radiosity.h"

#include <fmt/format.h>

#include "core/error.h"
#include "core/parallel.h"
#include "integrators/direct_lighting.h"
#include "manylight/evaluate/brute_force.h"
#include "manylight/evaluate/importance_caching.h"
#include "manylight/evaluate/lightcuts.h"
#include "manylight/evaluate/lightslice.h"
#include "manylight/evaluate/mrcs.h"
#include "manylight/evaluate/stochastic_lightcuts.h"
#include "manylight/kernel/point_vpl.h"
#include "render/pixel_loop.h"

namespace ml {

namespace {
float parse_bound(const ParamSet& p, const char* name) {
  std::string v = p.get_string(name, "none");
  if (v == "none" || v == "inf") return kInfinity;
  char* end = nullptr;
  float b = std::strtof(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size() || !(b > 0.f))
    fail("{}: parameter '{}' = '{}' must be a positive number or 'none'", p.origin(name), name, v);
  return b;
}

bool is_matrix_evaluator(const std::string& name) {
  return name == "mrcs" || name == "lightslice" || name == "importance-caching";
}

int get_count(const ParamSet& p, const char* name, int def, int min) {
  int v = p.get_int(name, def);
  if (v < min) fail("{}: parameter '{}' = {} must be at least {}", p.origin(name), name, v, min);
  return v;
}

// The whole-image evaluators (matrix_evaluator.h); like make_evaluator, each reads only its
// own parameters.
std::unique_ptr<MatrixEvaluator> make_matrix_evaluator(const ParamSet& p, const std::string& name) {
  if (name == "mrcs") {
    MrcsOptions o;
    o.rows = get_count(p, "rows", o.rows, 1);
    o.clusters = get_count(p, "clusters", o.clusters, 1);
    return std::make_unique<MrcsEvaluator>(o);
  }
  if (name == "lightslice") {
    LightSliceOptions o;
    o.slices = get_count(p, "slices", o.slices, 1);
    o.clusters = get_count(p, "clusters", o.clusters, 1);
    o.refined = get_count(p, "refined", o.refined, 0);
    o.neighbors = get_count(p, "neighbors", o.neighbors, 1);
    if (o.refined != 0 && o.refined < o.clusters)
      fail("{}: parameter 'refined' = {} must be at least clusters = {}", p.origin("refined"), o.refined, o.clusters);
    return std::make_unique<LightSliceEvaluator>(o);
  }
  ImportanceCachingOptions o;
  o.caches = get_count(p, "caches", o.caches, 1);
  o.samples = get_count(p, "samples", o.samples, 1);
  o.cache_neighbors = get_count(p, "cache_neighbors", o.cache_neighbors, 1);
  return std::make_unique<ImportanceCachingEvaluator>(o);
}

// The `evaluator` parameter; each reads only its own parameters, so that one given to another
// evaluator is reported as unused. Null for a whole-image evaluator (make_matrix_evaluator).
std::unique_ptr<VPLEvaluator> make_evaluator(const ParamSet& p, const char* def) {
  std::string name = p.get_string("evaluator", def);
  if (is_matrix_evaluator(name)) return nullptr;
  if (name == "brute") return std::make_unique<BruteForceEvaluator>();
  if (name == "lightcuts") {
    LightcutsOptions o;
    o.threshold = p.get_float("threshold", o.threshold);
    o.max_cut = p.get_int("max_cut", o.max_cut);
    return std::make_unique<LightcutsEvaluator>(o);
  }
  if (name == "stochastic") {
    StochasticLightcutsOptions o;
    // max_cut (what --max-cut sets for every cut-based method) is the same thing by another name.
    if (p.has("max_cut") && p.has("cut_size"))
      fail("stochastic lightcuts: give 'cut_size' ({}) or 'max_cut' ({}), not both", p.origin("cut_size"),
           p.origin("max_cut"));
    o.cut_size = p.get_int(p.has("max_cut") ? "max_cut" : "cut_size", o.cut_size);
    return std::make_unique<StochasticLightcutsEvaluator>(o);
  }
  fail("{}: parameter 'evaluator' must be 'brute', 'lightcuts', 'stochastic', 'mrcs', 'lightslice' or "
       "'importance-caching', not '{}'",
       p.origin("evaluator"), name);
}

}  // namespace

InstantRadiosity::InstantRadiosity(const ParamSet& p, const IRMethod& method)
    : name_(method.name),
      vpls_(size_t(p.get_int("vpls", 1000))),
      passes_(p.get_int("passes", 1)),
      max_depth_(p.get_int("max_depth", -1)),
      rr_depth_(p.get_int("rr_depth", 1)),
      specular_depth_(p.get_int("specular_depth", 8)),
      clamp_(parse_bound(p, "clamp")),
      clamping_(p.get_float("clamping", 0.f)),
      clamp_contribution_(parse_bound(p, "clamp_contribution")),
      evaluator_(make_evaluator(p, method.evaluator)) {
  if (!evaluator_) matrix_evaluator_ = make_matrix_evaluator(p, p.get_string("evaluator", method.evaluator));
  std::string direct = p.get_string("direct", method.direct);
  if (direct != "nee" && direct != "vpl") fail("ir: parameter 'direct' must be 'nee' or 'vpl', not '{}'", direct);
  direct_as_vpls_ = direct == "vpl";
  if (int64_t(vpls_) <= 0 || vpls_ > (size_t(1) << 26)) fail("ir: vpls must be in [1, 2^26], not {}", p.get_int("vpls", 0));
  if (passes_ < 1) fail("ir: passes must be at least 1, not {}", passes_);
  if (max_depth_ < -1 || max_depth_ == 0) fail("ir: max_depth must be -1 (unbounded) or at least 1, not {}", max_depth_);
  if (clamping_ < 0.f || clamping_ > 1.f) fail("ir: clamping must be in [0, 1], not {}", clamping_);
  if (p.has("clamp") && clamping_ > 0.f) fail("ir: give either 'clamp' (absolute bound) or 'clamping' (relative), not both");
  if (dynamic_cast<const LightcutsEvaluator*>(evaluator_.get())) {
    reconstruction_ = p.get_int("reconstruction", 0);
    if (reconstruction_ < 0)
      fail("{}: parameter 'reconstruction' = {} must be 0 (off) or a sample spacing in pixels", p.origin("reconstruction"),
           reconstruction_);
  }
  // singularity=screen-space|local is read here (ir_local_compensation.h); IRSingularity then
  // sees the bounded point kernel it implies.
  local_comp_ = parse_local_compensation(p, p.get_string("evaluator", method.evaluator),
                                         evaluator_ != nullptr && reconstruction_ == 0, max_depth_);
  ParamSet singularity_params = p;
  if (local_comp_.active()) singularity_params.set("singularity", "clamp", p.origin("singularity"));
  // The copy only when overridden: reads through p mark vsl_* / compensation_depth as used.
  singularity_ = std::make_unique<IRSingularity>(local_comp_.active() ? singularity_params : p,
                                                 clamp_ < kInfinity || clamping_ > 0.f,
                                                 p.get_string("evaluator", method.evaluator),
                                                 evaluator_ != nullptr && reconstruction_ == 0);
}

float InstantRadiosity::g_bound(const Scene& scene) const {
  if (clamping_ > 0.f) {
    float dmin = clamping_ * scene.bounding_radius();  // G <= 1/d^2: a minimum distance
    return 1.f / (dmin * dmin);
  }
  return clamp_;
}

int InstantRadiosity::total_spp(int requested, bool explicit_request) {
  // Each pass is one VPL set; --spp, when given, is the samples per pixel within a pass.
  spp_per_pass_ = explicit_request ? requested : 1;
  return spp_per_pass_ * passes_;
}

int InstantRadiosity::pass_spp(int, int spp_left) const { return std::max(1, std::min(spp_per_pass_, spp_left)); }

std::string InstantRadiosity::to_string() const {
  return fmt::format("instant radiosity: {} VPLs x {} passes, direct by {}, G bound {}, clamping {}, max_depth {}; {}{}",
                     vpls_, passes_, direct_as_vpls_ ? "VPLs" : "NEE", clamp_, clamping_, max_depth_,
                     evaluator_ ? evaluator_->to_string() : matrix_evaluator_->to_string(),
                     reconstruction_ > 0 ? fmt::format("; reconstruction cuts every {} pixels", reconstruction_) : "") +
         (local_comp_.active() ? "; " + local_comp_.to_string() : std::string());
}

VPLSet InstantRadiosity::generate(const Scene& scene, uint64_t seed, int pass, uint64_t& rays) const {
  RandomWalkOptions o;
  o.target_vpls = vpls_;
  o.max_depth = max_depth_;
  o.direct_as_vpls = direct_as_vpls_;
  o.rr_depth = rr_depth_;
  o.seed = hash_combine(seed, uint64_t(pass) + 1);
  return generate_random_walk_vpls(scene, o, rays);
}

bool InstantRadiosity::trace_receiver(const Scene& scene, const Ray& camera_ray, Sampler& sampler, LocalCounts& counts,
                                      Receiver& r, RGB& L, RGB& beta) const {
  L = RGB(0.f);
  beta = RGB(1.f);
  Ray ray = camera_ray;
  // Follow delta bounces (mirrors, glass) from the camera; shade at the first surface with a
  // non-delta lobe. Emitters seen directly or through delta bounces count in full.
  for (int depth = 1;; ++depth) {
    SurfaceInteraction si;
    ++counts.closest_rays;
    if (!scene.intersect(ray, si)) {
      for (int l : scene.infinite_lights()) L += beta * scene.lights[size_t(l)]->le_infinite(ray.d);
      return false;
    }
    if (si.light >= 0) L += beta * scene.lights[size_t(si.light)]->le(si.ns(), -ray.d);
    if (max_depth_ >= 0 && depth >= max_depth_) return false;
    const BSDF& bsdf = *si.bsdf;
    r = Receiver{si, si.to_local(-ray.d), BSDFContext{si.uv, TransportMode::Radiance}};
    if (bsdf.has_non_delta()) {
      // Direct light: path length depth + 1.
      if (!direct_as_vpls_) L += beta * estimate_direct(scene, si, r.wo, r.ctx, sampler, counts);
      // A VPL at light-path vertex i makes a path of depth + 1 + i segments.
      if (max_depth_ >= 0) r.max_vpl_depth = uint32_t(std::max(0, max_depth_ - depth - 1));
      prepare_receiver(r);
      return true;
    }
    if (depth > specular_depth_) return false;
    float u_lobe = sampler.next_1d();
    BSDFSample bs = bsdf.sample(r.ctx, r.wo, u_lobe, sampler.next_2d());
    if (!bs.valid()) return false;
    beta *= bs.weight;
    ray = si.spawn(si.to_world(bs.wi));
  }
}

RGB InstantRadiosity::li(const Scene& scene, const Ray& camera_ray, const VPLSet& vpls, Sampler& sampler,
                         LocalCounts& counts, ShadeCounts& shade) const {
  if (!evaluator_)
    fail("ir: {} needs every receiver of the image before shading; li() shades one alone",
         matrix_evaluator_->to_string());
  thread_local EvalScratch scratch;
  Timer t_li;  // the compensation's share of li() time (IRSingularity::split_shading_seconds)
  Receiver r;
  RGB L, beta;
  if (!trace_receiver(scene, camera_ray, sampler, counts, r, L, beta)) return L;
  ShadeCounts sc;
  L += beta * evaluator_->shade(scene, r, vpls, *kernel_, scratch, sc);
  counts.shadow_rays += sc.shadow_rays;
  shade.shadow_rays += sc.shadow_rays;
  shade.cut_size += sc.cut_size;
  shade.max_cut_size = std::max(shade.max_cut_size, sc.max_cut_size);
  ++shade.receivers;
  shade.bounded_luminance += sc.bounded_luminance * beta.luminance();
  shade.unbounded_luminance += sc.unbounded_luminance * beta.luminance();
  if (singularity_->mode() == IRSingularity::Mode::Compensate) {
    ShadeCounts cc;  // §5.1: the residual the bound removed, restored by path tracing
    L += beta * singularity_->compensate(scene, r, vpls, *kernel_, *evaluator_, sampler, counts, cc);
    shade.shadow_rays += cc.shadow_rays;
    singularity_->add_li_seconds(t_li.seconds());
  }
  return L;
}

void InstantRadiosity::render_pass(const Scene& scene, const RenderOptions& opt, int pass, int first_sample, int spp,
                                   Film& film, RenderStats& stats, const ProgressFn& progress) {
  if (!kernel_) kernel_ = singularity_->make_kernel(g_bound(scene), clamp_contribution_);
  singularity_->prepare(g_bound(scene), direct_as_vpls_);
  Timer t_gen;
  uint64_t rays = 0;
  VPLSet set = generate(scene, opt.seed, pass, rays);
  stats.add_seconds("vpl_generation", t_gen.seconds());
  stats.closest_rays += rays;
  stats.values["vpls_per_pass"] = double(set.size());
  stats.values["light_paths_per_pass"] = double(set.light_paths);
  stats.values["vpl_bytes_per_pass"] = double(set.bytes());
  kernel_->prepare(scene, set);
  singularity_->attach_radii(*kernel_, set);
  if (evaluator_) {
    evaluator_->prepare(scene, set);
    evaluator_->add_stats(stats);
  }

  Timer t_shade;
  pixel_passes_ += uint64_t(film.width()) * uint64_t(film.height());
  if (matrix_evaluator_) {
    render_pass_matrix(scene, opt, pass, set, first_sample, spp, film, stats, progress);
  } else if (local_comp_.active()) {
    render_pass_local_compensation(scene, opt, pass, set, first_sample, spp, film, stats, progress);
  } else if (reconstruction_ > 0) {
    render_pass_reconstruction(scene, opt, set, first_sample, spp, film, stats, progress);
  } else {
    render_pass_pixels(scene, opt, set, first_sample, spp, film, stats, progress);
  }
  singularity_->split_shading_seconds(t_shade.seconds(), stats);  // "shading" (+ "compensation")
  // §5: the share of the VPL lighting that bounding removed (0 when unbounded).
  const ShadeCounts& p = pass_sum_;
  stats.values["bounding_removed_fraction"] =
      p.unbounded_luminance > 0 ? 1.0 - p.bounded_luminance / p.unbounded_luminance : 0.0;
  // Evaluator figures over all passes so far: shadow rays per shaded receiver and, for the
  // cut-based evaluators, the cut sizes (§6.2).
  if (p.receivers > 0) {
    stats.values["shadow_rays_per_receiver"] = double(p.shadow_rays) / double(p.receivers);
    // Per pixel and pass: all of a pixel's receiver samples (--spp) together.
    stats.values["shadow_rays_per_pixel"] = double(p.shadow_rays) / double(pixel_passes_);
    if (p.cut_size > 0) {
      stats.values["avg_cut_size"] = double(p.cut_size) / double(p.receivers);
      stats.values["max_cut_size"] = double(p.max_cut_size);
    }
  }
}

void InstantRadiosity::render_pass_pixels(const Scene& scene, const RenderOptions& opt, const VPLSet& set,
                                          int first_sample, int spp, Film& film, RenderStats& stats,
                                          const ProgressFn& progress) {
  std::atomic<double> bounded{0}, unbounded{0};
  std::atomic<uint64_t> cut{0}, max_cut{0}, receivers{0}, eval_rays{0};
  render_pixels(scene, opt, first_sample, spp, film, stats, progress,
                [&](const Ray& ray, Sampler& sampler, LocalCounts& counts) {
                  ShadeCounts sc;
                  RGB L = li(scene, ray, set, sampler, counts, sc);
                  bounded.fetch_add(sc.bounded_luminance, std::memory_order_relaxed);
                  unbounded.fetch_add(sc.unbounded_luminance, std::memory_order_relaxed);
                  if (sc.receivers) {
                    receivers.fetch_add(sc.receivers, std::memory_order_relaxed);
                    eval_rays.fetch_add(sc.shadow_rays, std::memory_order_relaxed);
                    cut.fetch_add(sc.cut_size, std::memory_order_relaxed);
                    atomic_max(max_cut, sc.max_cut_size);
                  }
                  return L;
                });
  pass_sum_.add(ShadeCounts{.shadow_rays = eval_rays.load(),
                            .bounded_luminance = bounded.load(),
                            .unbounded_luminance = unbounded.load(),
                            .cut_size = cut.load(),
                            .max_cut_size = max_cut.load(),
                            .receivers = receivers.load()});
}

std::unique_ptr<Integrator> create_instant_radiosity(const ParamSet& params) {
  return std::make_unique<InstantRadiosity>(params);
}

std::unique_ptr<Integrator> create_lightcuts(const ParamSet& params) {
  return std::make_unique<InstantRadiosity>(params, IRMethod{"lightcuts", "lightcuts", "vpl"});
}

std::unique_ptr<Integrator> create_stochastic_lightcuts(const ParamSet& params) {
  return std::make_unique<InstantRadiosity>(params, IRMethod{"stochastic-lightcuts", "stochastic", "vpl"});
}

std::unique_ptr<Integrator> create_mrcs(const ParamSet& params) {
  return std::make_unique<InstantRadiosity>(params, IRMethod{"mrcs", "mrcs", "vpl"});
}

std::unique_ptr<Integrator> create_lightslice(const ParamSet& params) {
  return std::make_unique<InstantRadiosity>(params, IRMethod{"lightslice", "lightslice", "vpl"});
}

std::unique_ptr<Integrator> create_importance_caching(const ParamSet& params) {
  return std::make_unique<InstantRadiosity>(params, IRMethod{"importance-caching", "importance-caching", "nee"});
}

}  // namespace ml
