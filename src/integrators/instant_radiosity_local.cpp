// Instant radiosity with whole-image bias compensation (ir_local_compensation.h):
// singularity=screen-space (§5.2, Novák et al. 2011) and singularity=local (§5.3, Davidovič
// et al. 2010). Sample index by sample index, every pixel's camera path is traced to its
// receiver and shaded by the bounded global VPLs with the per-pixel loop's random numbers
// (pixel_sampler(seed, pixel, sample)), so the bounded part is exactly the plain IR image;
// then the compensation of the residual G_r = max(G - b, 0) for the whole image is added,
// times each camera path's throughput. The light the compensation starts from (the source
// of T_r) is the bounded solution B = T Le + T_b L̂ at a surface: direct light by a NEE
// estimate of its own (the pixel's NEE is already folded into its sample with the path
// throughput) plus the bounded VPL light; with direct=vpl the direct light is bounded too,
// so the source is Le + T_b (Le + L̂) (T_r then also restores the bounded direct light).
// Deterministic for any thread count: pixels and tiles write only their own slots and every
// random number depends only on (seed, pass, sample index, pixel or tile).
#include <algorithm>
#include <atomic>
#include <cmath>

#include <fmt/format.h>

#include "core/error.h"
#include "core/parallel.h"
#include "integrators/direct_lighting.h"
#include "integrators/instant_radiosity.h"
#include "manylight/compensate/local_vpls.h"
#include "manylight/compensate/screen_space.h"
#include "render/image_sample_sums.h"
#include "render/pixel_loop.h"

namespace ml {

std::string LocalCompensation::to_string() const {
  switch (mode) {
    case Mode::ScreenSpace: return fmt::format("screen-space compensation ({} iterations)", ss_iterations);
    case Mode::Local: return fmt::format("local VPLs ({} per {}x{} tile)", local_vpls, tile, tile);
    default: return "no whole-image compensation";
  }
}

LocalCompensation parse_local_compensation(const ParamSet& p, const std::string& evaluator, bool per_receiver,
                                           int max_depth) {
  LocalCompensation c;
  if (!p.has("singularity")) return c;
  const std::string m = p.get_string("singularity", "clamp");
  if (m == "screen-space") {
    c.mode = LocalCompensation::Mode::ScreenSpace;
    c.ss_iterations = p.get_int("ss_iterations", c.ss_iterations);
    if (c.ss_iterations < 1 || c.ss_iterations > 16)
      fail("{}: parameter 'ss_iterations' = {} must be in [1, 16]", p.origin("ss_iterations"), c.ss_iterations);
  } else if (m == "local") {
    c.mode = LocalCompensation::Mode::Local;
    c.tile = p.get_int("local_tile", c.tile);
    c.local_vpls = p.get_int("local_vpls", c.local_vpls);
    if (c.tile < 1 || c.tile > 256)
      fail("{}: parameter 'local_tile' = {} must be in [1, 256] pixels", p.origin("local_tile"), c.tile);
    if (c.local_vpls < 1 || c.local_vpls > (1 << 20))
      fail("{}: parameter 'local_vpls' = {} must be in [1, 2^20]", p.origin("local_vpls"), c.local_vpls);
  } else {
    return c;
  }
  if (!per_receiver)
    fail("{}: singularity '{}' needs a per-receiver evaluator (brute, lightcuts, stochastic) without reconstruction "
         "cuts, not '{}'",
         p.origin("singularity"), m, evaluator);
  if (max_depth != -1)
    fail("{}: singularity '{}' adds bounces of no fixed count: it needs max_depth = -1, not {}", p.origin("singularity"),
         m, max_depth);
  return c;
}

void InstantRadiosity::render_pass_local_compensation(const Scene& scene, const RenderOptions& opt, int pass,
                                                      const VPLSet& set, int first_sample, int spp, Film& film,
                                                      RenderStats& stats, const ProgressFn& progress) {
  const int w = film.width(), h = film.height();
  const size_t n = size_t(w) * size_t(h);
  const float b = g_bound(scene);
  std::vector<Receiver> receivers(n);
  std::vector<const Receiver*> rec_ptr(n);
  std::vector<ScreenPoint> points(n);
  std::vector<RGB> L(n), beta(n), vpl_light(n);
  ImageSampleSums sums(w, h);
  std::atomic<double> bounded{0}, unbounded{0};
  std::atomic<uint64_t> n_receivers{0}, eval_rays{0}, cut{0};
  std::atomic<uint64_t> max_cut{0};
  ScreenSpaceCounts ss_counts;
  LocalVplCounts lv_counts;
  double comp_seconds = 0;
  const Vec3 eye = scene.camera.position();
  const bool screen = local_comp_.mode == LocalCompensation::Mode::ScreenSpace;

  // The source of T_r at a surface point seen from direction wo (world): B, or Le + B.
  auto source = [&](const SurfaceInteraction& si, const Receiver& r, const RGB& vpl, Sampler& sampler,
                    LocalCounts& lc) {
    RGB s = vpl;
    if (!direct_as_vpls_) {
      s += estimate_direct(scene, si, r.wo, r.ctx, sampler, lc);
    } else if (si.light >= 0) {
      s += scene.lights[size_t(si.light)]->le(si.ns(), si.to_world(r.wo));
    }
    return s;
  };

  for (int s = first_sample; s < first_sample + spp; ++s) {
    const uint64_t sample_seed = hash_combine(hash_combine(opt.seed, uint64_t(pass) + 1), uint64_t(s));
    parallel_for(size_t(h), 1, [&](size_t y0, size_t y1) {
      thread_local EvalScratch scratch;
      LocalCounts lc;
      double nb = 0, nu = 0;
      uint64_t nr = 0, er = 0, cs = 0, mc = 0;
      for (size_t y = y0; y < y1; ++y)
        for (int x = 0; x < w; ++x) {
          const size_t p = y * size_t(w) + size_t(x);
          Sampler sampler = pixel_sampler(opt.seed, x, int(y), w, s);
          Vec2 off = sample_pixel_filter(scene.film, sampler.next_2d());
          Vec2 lens = sampler.next_2d();
          const Vec2 fp(float(x) + 0.5f + off.x, float(y) + 0.5f + off.y);
          Ray ray = scene.camera.generate_ray(fp, lens);
          ++lc.camera_rays;
          rec_ptr[p] = nullptr;
          points[p] = ScreenPoint{};
          vpl_light[p] = RGB(0.f);
          if (!trace_receiver(scene, ray, sampler, lc, receivers[p], L[p], beta[p])) continue;
          const Receiver& r = receivers[p];
          ShadeCounts sc;
          vpl_light[p] = evaluator_->shade(scene, r, set, *kernel_, scratch, sc);
          lc.shadow_rays += sc.shadow_rays;
          ++nr;
          er += sc.shadow_rays;
          cs += sc.cut_size;
          mc = std::max(mc, sc.max_cut_size);
          nb += sc.bounded_luminance * beta[p].luminance();
          nu += sc.unbounded_luminance * beta[p].luminance();
          rec_ptr[p] = &r;
          if (!screen) continue;
          // A screen-space source only where the camera sees the receiver directly: through
          // delta bounces the pixel's footprint is not the surface's.
          const Vec3 hit = ray.o + ray.d * r.si.t;
          if (length(hit - r.si.p) > 1e-3f * (1.f + r.si.t)) continue;
          // The pixel's footprint: the rays through its edge midpoints met with the tangent plane.
          auto on_plane = [&](float dx, float dy) {
            Ray q = scene.camera.generate_ray(Vec2(fp.x + dx, fp.y + dy), Vec2(0.5f, 0.5f));
            return q.o + q.d * (dot(r.si.p - q.o, r.si.ng) / dot(q.d, r.si.ng));
          };
          Ray rx = scene.camera.generate_ray(Vec2(fp.x + 1.f, fp.y), Vec2(0.5f, 0.5f));
          Ray ry = scene.camera.generate_ray(Vec2(fp.x, fp.y + 1.f), Vec2(0.5f, 0.5f));
          Ray rc = scene.camera.generate_ray(fp, Vec2(0.5f, 0.5f));
          const float omega = std::abs(dot(cross(rx.d - rc.d, ry.d - rc.d), rc.d));  // pixel solid angle
          Sampler src_sampler(hash_combine(sample_seed, p), 1);
          ScreenPoint& sp = points[p];
          sp.p = r.si.p;
          sp.n = r.wo.z >= 0.f ? r.si.ns() : -r.si.ns();
          sp.area = screen_pixel_area(eye, r.si.p, r.si.ng, omega);  // |cos| clamped at grazing angles
          sp.e1 = on_plane(0.5f, 0.f) - on_plane(-0.5f, 0.f);
          sp.e2 = on_plane(0.f, 0.5f) - on_plane(0.f, -0.5f);
          const float par = length(cross(sp.e1, sp.e2));
          if (std::isfinite(par) && par > 0.f && sp.area > 0.f) {
            const float k = std::sqrt(std::min(1.f, sp.area / par));  // the same clamp on the footprint
            sp.e1 = sp.e1 * k;
            sp.e2 = sp.e2 * k;
            sp.area = par * k * k;
          } else {
            sp.e1 = sp.e2 = Vec3(0.f, 0.f, 0.f);  // no footprint: the disk rule
          }
          sp.source = source(r.si, r, vpl_light[p], src_sampler, lc);
        }
      lc.flush(stats);
      bounded.fetch_add(nb, std::memory_order_relaxed);
      unbounded.fetch_add(nu, std::memory_order_relaxed);
      n_receivers.fetch_add(nr, std::memory_order_relaxed);
      eval_rays.fetch_add(er, std::memory_order_relaxed);
      cut.fetch_add(cs, std::memory_order_relaxed);
      atomic_max(max_cut, mc);
    });

    Timer t_comp;
    std::vector<RGB> comp;
    if (screen) {
      ScreenSpaceOptions o;
      o.g_bound = b;
      o.iterations = local_comp_.ss_iterations;
      comp = screen_space_compensation(rec_ptr, points, w, h, o, ss_counts);
    } else {
      LocalVplOptions o;
      o.g_bound = b;
      o.tile = local_comp_.tile;
      o.local_vpls = local_comp_.local_vpls;
      auto src = [&](const SurfaceInteraction& si, const Vec3& wo, Sampler& sampler, LocalCounts& lc) {
        thread_local EvalScratch scratch;
        Receiver ry{si, si.to_local(wo), BSDFContext{si.uv, TransportMode::Radiance}};
        prepare_receiver(ry);
        ShadeCounts sc;
        RGB vpl = evaluator_->shade(scene, ry, set, *kernel_, scratch, sc);
        lc.shadow_rays += sc.shadow_rays;
        return source(si, ry, vpl, sampler, lc);
      };
      comp = local_vpl_compensation(scene, rec_ptr, w, h, o, sample_seed, src, lv_counts, stats);
    }
    comp_seconds += t_comp.seconds();

    LocalCounts lc;
    for (size_t p = 0; p < n; ++p) {
      RGB sample = L[p];
      if (rec_ptr[p]) sample += beta[p] * (vpl_light[p] + comp[p]);
      sums.add(p, sample, lc);
    }
    lc.flush(stats);
    if (progress) progress(double(s - first_sample + 1) / double(spp));
  }
  sums.add_to(film);
  // render_pass() books the whole call as "shading": move the compensation's share out of it.
  stats.add_seconds("compensation", comp_seconds);
  stats.add_seconds("shading", -comp_seconds);
  if (screen) {
    stats.values["ss_pair_evals"] += double(ss_counts.pair_evals);
    stats.values["ss_group_evals"] += double(ss_counts.group_evals);
  } else {
    stats.values["local_vpls"] += double(lv_counts.local_vpls);
    stats.values["local_vpl_contributions"] += double(lv_counts.contributions);
  }
  pass_sum_.add(ShadeCounts{.shadow_rays = eval_rays.load(),
                            .bounded_luminance = bounded.load(),
                            .unbounded_luminance = unbounded.load(),
                            .cut_size = cut.load(),
                            .max_cut_size = max_cut.load(),
                            .receivers = n_receivers.load()});
}

}  // namespace ml
