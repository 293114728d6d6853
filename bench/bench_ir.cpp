// Instant radiosity benchmarks (issue: instant radiosity):
//   * shadow rays per second inside the brute-force shading loop (kernel + batching + sums)
//     against raw Embree occlusion on exactly the same rays: the loop should reach >= 70%;
//   * VPL generation time and memory for 10^4, 10^5, 10^6 VPLs.
// MANYLIGHT_BENCH_IR_SCENE overrides the scene (default: the Sponza atrium).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>

#include "integrators/many_light.h"
#include "bench_scene.h"
#include "io/loaders.h"
#include "manylight/evaluate/brute_force.h"
#include "manylight/generate/random_walk.h"
#include "manylight/kernel/point_vpl.h"

using namespace ml;

namespace {

const Scene& ir_scene() {
  static std::unique_ptr<Scene> scene = bench::load_bench_scene("MANYLIGHT_BENCH_IR_SCENE", 64, 36);
  return *scene;
}

struct ShadingSetup {
  VPLSet vpls;
  std::vector<Receiver> receivers;
  std::vector<Ray> rays;  // every shadow ray the loop casts, in order
};

const ShadingSetup& shading_setup() {
  static ShadingSetup setup = [] {
    const Scene& s = ir_scene();
    ShadingSetup st;
    RandomWalkOptions o;
    o.target_vpls = 1000;
    o.direct_as_vpls = true;
    uint64_t rays = 0;
    st.vpls = generate_random_walk_vpls(s, o, rays);
    for (int y = 0; y < s.film.height; ++y)
      for (int x = 0; x < s.film.width; ++x) {
        Ray ray = s.camera.generate_ray(Vec2(x + 0.5f, y + 0.5f), Vec2(0.5f, 0.5f));
        SurfaceInteraction si;
        if (!s.intersect(ray, si) || !si.bsdf->has_non_delta()) continue;
        Receiver r{si, si.to_local(-ray.d), BSDFContext{si.uv, TransportMode::Radiance}};
        prepare_receiver(r);
        st.receivers.push_back(r);
      }
    PointVPLKernel k(kInfinity, kInfinity);
    k.prepare(s, st.vpls);
    for (const Receiver& r : st.receivers)
      for (size_t j = 0; j < st.vpls.size(); ++j) {
        KernelEval e = k.eval_index(s, r, st.vpls, j);
        if (e.valid()) st.rays.push_back(e.shadow);
      }
    return st;
  }();
  return setup;
}

void BM_IRShadingLoop(benchmark::State& state) {
  const Scene& s = ir_scene();
  const ShadingSetup& st = shading_setup();
  BruteForceEvaluator bf;
  PointVPLKernel k(kInfinity, kInfinity);
  k.prepare(s, st.vpls);
  EvalScratch scratch;
  uint64_t rays = 0;
  for (auto _ : state) {
    ShadeCounts c;
    RGB sum;
    for (const Receiver& r : st.receivers) sum += bf.shade(s, r, st.vpls, k, scratch, c);
    benchmark::DoNotOptimize(sum);
    rays += c.shadow_rays;
  }
  state.counters["shadow_rays_per_s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
}

void BM_IRRawOcclusionSameRays(benchmark::State& state) {
  const Scene& s = ir_scene();
  const ShadingSetup& st = shading_setup();
  std::vector<uint8_t> out(256);
  uint64_t rays = 0;
  for (auto _ : state) {
    for (size_t i = 0; i < st.rays.size(); i += 256) {
      size_t n = std::min<size_t>(256, st.rays.size() - i);
      s.accel().occluded_batch(std::span<const Ray>(st.rays.data() + i, n), std::span<uint8_t>(out.data(), n));
    }
    benchmark::DoNotOptimize(out.data());
    rays += st.rays.size();
  }
  state.counters["shadow_rays_per_s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
}

void BM_VPLGeneration(benchmark::State& state) {
  const Scene& s = ir_scene();
  RandomWalkOptions o;
  o.target_vpls = size_t(state.range(0));
  size_t bytes = 0;
  for (auto _ : state) {
    uint64_t rays = 0;
    VPLSet set = generate_random_walk_vpls(s, o, rays);
    bytes = set.bytes();
    benchmark::DoNotOptimize(set.vpls.data());
    ++o.seed;
  }
  state.counters["MB"] = double(bytes) / 1e6;
  state.counters["bytes_per_vpl"] = double(sizeof(VPL));
}

}  // namespace

BENCHMARK(BM_IRShadingLoop)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_IRRawOcclusionSameRays)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_VPLGeneration)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
