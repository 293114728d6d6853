#include "integrators/mdlc.h"

#include <fmt/format.h>

#include <atomic>
#include <cstdlib>

#include "core/error.h"
#include "core/parallel.h"
#include "integrators/instant_radiosity.h"
#include "manylight/evaluate/multidimensional_lightcuts.h"
#include "manylight/kernel/point_vpl.h"
#include "render/pixel_loop.h"

namespace ml {

namespace {

// clamp_contribution as instant radiosity reads it: a positive number or "none".
float contribution_clamp(const ParamSet& p) {
  std::string v = p.get_string("clamp_contribution", "none");
  if (v == "none" || v == "inf") return kInfinity;
  char* end = nullptr;
  float c = std::strtof(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size() || !(c > 0.f))
    fail("{}: parameter 'clamp_contribution' = '{}' must be a positive number or 'none'",
         p.origin("clamp_contribution"), v);
  return c;
}

MDLCOptions mdlc_options(const ParamSet& p) {
  MDLCOptions o;
  o.threshold = p.get_float("threshold", o.threshold);
  o.max_cut = p.get_int("max_cut", o.max_cut);
  if (p.has("max_cut") && o.max_cut < 1)
    fail("{}: parameter 'max_cut' = {} must be at least 1 (node pairs per pixel; the default is {} per receiver "
         "sample)",
         p.origin("max_cut"), o.max_cut, MDLCOptions::kPairsPerSample);
  return o;
}

class MDLCIntegrator final : public Integrator {
 public:
  explicit MDLCIntegrator(const ParamSet& p)
      : ir_(check_params(p), IRMethod{"mdlc", "brute", "vpl"}),
        mdlc_(mdlc_options(p)),
        clamp_contribution_(contribution_clamp(p)),
        passes_(p.get_int("passes", 1)),
        spp_param_(p.has("spp") ? p.get_int("spp", 8) : 0) {
    if (p.has("spp") && (spp_param_ < 1 || spp_param_ > 4096))
      fail("{}: parameter 'spp' = {} must be in [1, 4096] (receiver samples per pixel)", p.origin("spp"), spp_param_);
  }
  std::string name() const override { return "mdlc"; }
  int total_spp(int requested, bool explicit_request) override {
    spp_ = spp_param_ > 0 ? spp_param_ : (explicit_request ? std::clamp(requested, 1, 4096) : 8);
    return spp_ * passes_;
  }
  // A pass shades all of a pixel's receivers in one cut, so it never splits them.
  int pass_spp(int, int spp_left) const override { return std::max(1, std::min(spp_, spp_left)); }
  void render_pass(const Scene& scene, const RenderOptions& opt, int pass, int first_sample, int spp, Film& film,
                   RenderStats& stats, const ProgressFn& progress) override;
  std::string to_string() const override {
    return fmt::format("mdlc: {} receiver samples per pixel; {}; VPLs from {}", spp_, mdlc_.to_string(),
                       ir_.to_string());
  }

 private:
  static const ParamSet& check_params(const ParamSet& p) {
    // The gather x light cut is the evaluator: instant radiosity's own would go unused.
    if (p.has("evaluator")) fail("{}: parameter 'evaluator' does not apply to mdlc", p.origin("evaluator"));
    return p;
  }

  InstantRadiosity ir_;
  MultidimensionalLightcuts mdlc_;
  std::unique_ptr<PointVPLKernel> kernel_;
  float clamp_contribution_;
  int passes_, spp_param_, spp_ = 8;
  uint64_t pixels_ = 0, pairs_ = 0, rays_ = 0, gather_nodes_ = 0, receivers_ = 0;
};

void MDLCIntegrator::render_pass(const Scene& scene, const RenderOptions& opt, int pass, int first_sample, int spp,
                                 Film& film, RenderStats& stats, const ProgressFn& progress) {
  if (!kernel_) kernel_ = std::make_unique<PointVPLKernel>(ir_.g_bound(scene), clamp_contribution_);
  Timer t_gen;
  uint64_t gen_rays = 0;
  VPLSet set = ir_.generate(scene, opt.seed, pass, gen_rays);
  stats.add_seconds("vpl_generation", t_gen.seconds());
  stats.closest_rays += gen_rays;
  stats.values["vpls_per_pass"] = double(set.size());
  kernel_->prepare(scene, set);
  mdlc_.prepare(scene, set);
  stats.add_seconds("light_tree", mdlc_.tree().stats().build_seconds);
  stats.values["light_tree_nodes"] = double(mdlc_.tree().stats().nodes);

  Timer t_shade;
  const int w = film.width(), h = film.height();
  const int tiles_x = (w + kTileSize - 1) / kTileSize, tiles_y = (h + kTileSize - 1) / kTileSize;
  const size_t n_tiles = size_t(tiles_x) * size_t(tiles_y);
  std::atomic<size_t> done{0};
  std::atomic<uint64_t> pairs{0}, rays{0}, gather_nodes{0}, receivers{0};
  parallel_for(n_tiles, 1, [&](size_t begin, size_t end) {
    std::vector<GatherSample> samples;
    for (size_t tile = begin; tile < end; ++tile) {
      LocalCounts counts;
      MDLCCounts mc;
      uint64_t tile_receivers = 0;
      const int x0 = int(tile % size_t(tiles_x)) * kTileSize, y0 = int(tile / size_t(tiles_x)) * kTileSize;
      for (int y = y0; y < std::min(y0 + kTileSize, h); ++y)
        for (int x = x0; x < std::min(x0 + kTileSize, w); ++x) {
          samples.clear();
          RGB direct(0.f);
          uint32_t n = 0;
          for (int s = first_sample; s < first_sample + spp; ++s) {
            // The same random numbers per (pixel, sample) as instant radiosity's pixel loop.
            Sampler sampler = pixel_sampler(opt.seed, x, y, w, s);
            Vec2 off = sample_pixel_filter(scene.film, sampler.next_2d());
            Vec2 lens = sampler.next_2d();
            Ray ray = scene.camera.generate_ray(Vec2(float(x) + 0.5f + off.x, float(y) + 0.5f + off.y), lens);
            ++counts.camera_rays;
            ++counts.samples;
            Receiver r;
            RGB L, beta;
            bool shade = ir_.trace_receiver(scene, ray, sampler, counts, r, L, beta);
            if (!Film::is_valid_sample(L) || (shade && !Film::is_valid_sample(beta))) {
              ++counts.rejected;
              continue;
            }
            ++n;
            direct += L;
            if (shade && !beta.is_black()) samples.push_back(GatherSample{r, beta});
          }
          if (n == 0) {
            film.add_sum(x, y, RGB(0.f), 0);
            continue;
          }
          for (GatherSample& g : samples) g.weight = g.weight / float(n);
          tile_receivers += samples.size();
          RGB v = mdlc_.shade_pixel(scene, samples, set, *kernel_, mc);
          RGB sum = direct + v * float(n);
          if (!Film::is_valid_sample(sum)) {
            counts.rejected += n;
            film.add_sum(x, y, RGB(0.f), 0);
            continue;
          }
          film.add_sum(x, y, sum, n);
        }
      counts.shadow_rays += mc.shadow_rays;
      counts.flush(stats);
      pairs.fetch_add(mc.pairs, std::memory_order_relaxed);
      rays.fetch_add(mc.shadow_rays, std::memory_order_relaxed);
      gather_nodes.fetch_add(mc.gather_nodes, std::memory_order_relaxed);
      receivers.fetch_add(tile_receivers, std::memory_order_relaxed);
      size_t d = ++done;
      if (progress) progress(double(d) / double(n_tiles));
    }
  });
  stats.add_seconds("shading", t_shade.seconds());
  pixels_ += uint64_t(w) * uint64_t(h);
  pairs_ += pairs.load();
  rays_ += rays.load();
  gather_nodes_ += gather_nodes.load();
  receivers_ += receivers.load();
  // Cut size as Walter et al. 2006 report it: node pairs per pixel (compare spp x the
  // Lightcuts cut size per receiver).
  const double px = double(std::max<uint64_t>(1, pixels_));
  stats.values["avg_pairs_per_pixel"] = double(pairs_) / px;
  stats.values["shadow_rays_per_pixel"] = double(rays_) / px;
  stats.values["receivers_per_pixel"] = double(receivers_) / px;
  stats.values["gather_nodes_per_pixel"] = double(gather_nodes_) / px;
}

}  // namespace

std::unique_ptr<Integrator> create_mdlc(const ParamSet& params) { return std::make_unique<MDLCIntegrator>(params); }

}  // namespace ml
