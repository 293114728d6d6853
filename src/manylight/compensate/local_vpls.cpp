#include "manylight/compensate/local_vpls.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "core/error.h"
#include "core/parallel.h"
#include "manylight/compensate/screen_space.h"

namespace ml {

std::vector<RGB> local_vpl_compensation(const Scene& scene, const std::vector<const Receiver*>& receivers, int w,
                                        int h, const LocalVplOptions& o, uint64_t seed, const LocalSourceFn& source,
                                        LocalVplCounts& counts, RenderStats& stats) {
  std::vector<RGB> comp(size_t(w) * size_t(h));
  if (!(o.g_bound < kInfinity) || o.local_vpls <= 0 || o.tile <= 0 || w <= 0 || h <= 0) return comp;
  const float b = o.g_bound;
  const int tiles_x = (w + o.tile - 1) / o.tile, tiles_y = (h + o.tile - 1) / o.tile;
  std::atomic<uint64_t> made{0}, pairs{0};
  parallel_for(size_t(tiles_x) * size_t(tiles_y), 1, [&](size_t t0, size_t t1) {
    std::vector<size_t> idx;
    std::vector<float> dist2s;  // receiver-to-y squared distances (0: skip)
    LocalCounts lc;
    uint64_t n_made = 0, n_pairs = 0;
    for (size_t t = t0; t < t1; ++t) {
      const int x0 = int(t % size_t(tiles_x)) * o.tile, y0 = int(t / size_t(tiles_x)) * o.tile;
      idx.clear();
      for (int y = y0; y < std::min(y0 + o.tile, h); ++y)
        for (int x = x0; x < std::min(x0 + o.tile, w); ++x)
          if (receivers[size_t(y) * size_t(w) + size_t(x)]) idx.push_back(size_t(y) * size_t(w) + size_t(x));
      if (idx.empty()) continue;
      const float m = float(idx.size());
      Sampler sampler(hash_combine(seed, uint64_t(t)), 0);
      for (int k = 0; k < o.local_vpls; ++k) {
        const size_t pick = idx[std::min(idx.size() - 1, size_t(sampler.next_1d() * m))];
        const Receiver& r0 = *receivers[pick];
        float u_lobe = sampler.next_1d();
        BSDFSample bs = r0.si.bsdf->sample(r0.ctx, r0.wo, u_lobe, sampler.next_2d());
        if (!bs.valid() || (bs.lobe & kLobeSpecular)) continue;
        const Vec3 dir = r0.si.to_world(bs.wi);
        if (!receiver_accepts(r0, bs.wi)) continue;  // through the surface: no leak
        SurfaceInteraction sy;
        ++lc.closest_rays;
        if (!scene.intersect(r0.si.spawn(dir), sy) || !sy.bsdf->has_non_delta()) continue;
        RGB Ly = source(sy, -dir, sampler, lc);
        if (Ly.is_black()) continue;
        ++n_made;
        // Normals on the side of y that x0 sees: y lights only that side (Lambertian y).
        const Vec3 ny = dot(sy.ns(), dir) < 0.f ? sy.ns() : -sy.ns();
        // p(y): the mixture of the tile's BSDF sampling densities, converted to area.
        dist2s.resize(idx.size());
        double p_sum = 0;
        for (size_t j = 0; j < idx.size(); ++j) {
          const Receiver& rj = *receivers[idx[j]];
          Vec3 d = sy.p - rj.si.p;
          float dist2 = length_squared(d);
          dist2s[j] = 0.f;
          if (!(dist2 > 0.f)) continue;
          Vec3 wj = d / std::sqrt(dist2);
          float pdf = rj.si.bsdf->pdf(rj.ctx, rj.wo, rj.si.to_local(wj));
          p_sum += double(pdf) * double(std::abs(dot(sy.ng, wj))) / double(dist2);
          dist2s[j] = dist2;
        }
        const double p_y = p_sum / double(m);
        if (!(p_y > 0.0)) continue;
        const RGB scale = Ly * float(1.0 / (double(o.local_vpls) * p_y));
        for (size_t j = 0; j < idx.size(); ++j) {
          const float dist2 = dist2s[j];
          if (!(dist2 > 0.f)) continue;
          const Receiver& rj = *receivers[idx[j]];
          Vec3 wj = (sy.p - rj.si.p) / std::sqrt(dist2);
          float cos_y = -dot(ny, wj);
          if (cos_y <= 0.f) continue;
          float cos_x;
          RGB f = receiver_f(rj, wj, cos_x);
          float g = cos_x * cos_y / dist2;
          if (g <= b || f.is_black()) continue;
          ++n_pairs;
          comp[idx[j]] += f * scale * (g - b);  // each pixel lives in one tile: no race
        }
      }
    }
    lc.flush(stats);
    made.fetch_add(n_made, std::memory_order_relaxed);
    pairs.fetch_add(n_pairs, std::memory_order_relaxed);
  });
  counts.local_vpls += made.load();
  counts.contributions += pairs.load();
  return comp;
}

namespace {

// Local VPLs over the image grid: the source at a local VPL's surface is the bounded solution
// there, the evaluator's VPL light at a fresh receiver plus its own direct light.
class LocalVplStage final : public Compensation {
 public:
  LocalVplStage(int tile, int local_vpls) : tile_(tile), local_vpls_(local_vpls) {}
  CompensationScope scope() const override { return CompensationScope::Image; }
  void prepare(const Scene&, const VPLKernel& kernel, bool direct_as_vpls) override {
    g_bound_ = kernel.bounds().g_bound;
    direct_as_vpls_ = direct_as_vpls;
  }
  void compensate_image(const Scene& scene, const ImageGrid& grid, const std::vector<RGB>&, const VPLSet& vpls,
                        const VPLKernel& kernel, const VPLEvaluator& evaluator, uint64_t sample_seed,
                        std::vector<RGB>& out, RenderStats& stats) override {
    std::vector<const Receiver*> rec(grid.size(), nullptr);
    for (size_t p = 0; p < grid.size(); ++p)
      if (grid.valid[p]) rec[p] = &grid.receivers[p];
    LocalVplOptions o;
    o.g_bound = g_bound_;
    o.tile = tile_;
    o.local_vpls = local_vpls_;
    auto src = [&](const SurfaceInteraction& si, const Vec3& wo, Sampler& sampler, LocalCounts& lc) {
      thread_local EvalScratch scratch;
      Receiver ry{si, si.to_local(wo), BSDFContext{si.uv, TransportMode::Radiance}};
      prepare_receiver(ry);
      ShadeCounts sc;
      RGB vpl = evaluator.shade(scene, ry, vpls, kernel, scratch, sc);
      lc.shadow_rays += sc.shadow_rays;
      return bounded_source(scene, si, ry, vpl, direct_as_vpls_, sampler, lc);
    };
    LocalVplCounts c;
    out = local_vpl_compensation(scene, rec, grid.width, grid.height, o, sample_seed, src, c, stats);
    stats.values["local_vpls"] += double(c.local_vpls);
    stats.values["local_vpl_contributions"] += double(c.contributions);
  }
  std::string incompatibility(const StagePipeline& p) const override { return bound_restoring_incompatibility(p, false, true); }
  std::string to_string() const override {
    return fmt::format("local VPLs ({} per {}x{} tile)", local_vpls_, tile_, tile_);
  }

 private:
  int tile_, local_vpls_;
  float g_bound_ = kInfinity;
  bool direct_as_vpls_ = false;
};

}  // namespace

std::vector<StageParam> local_vpl_params() {
  const LocalVplOptions d;
  return {{"local_tile", fmt::format("{}", d.tile), "tile edge in pixels"},
          {"local_vpls", fmt::format("{}", d.local_vpls), "camera paths (local VPL tries) per tile"}};
}

std::unique_ptr<Compensation> create_local_vpl_compensation(const ParamSet& p) {
  const LocalVplOptions d;
  const int tile = p.get_int("local_tile", d.tile), n = p.get_int("local_vpls", d.local_vpls);
  if (tile < 1 || tile > 256) fail("{}: parameter 'local_tile' = {} must be in [1, 256] pixels", p.origin("local_tile"), tile);
  if (n < 1 || n > (1 << 20)) fail("{}: parameter 'local_vpls' = {} must be in [1, 2^20]", p.origin("local_vpls"), n);
  return std::make_unique<LocalVplStage>(tile, n);
}

}  // namespace ml
