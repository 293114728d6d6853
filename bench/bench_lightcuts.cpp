// Lightcuts benchmarks (issue: Lightcuts, §6.2): shading time of Lightcuts (2%, max_cut
// 1000), Stochastic Lightcuts (cut_size 32) and brute force over the same VPL sets — direct
// light as VPLs plus indirect, 10^3 to 10^6 of them — at the receivers of a 32x18
// image of the Sponza atrium, with the average cut size and shadow rays per receiver; and the
// light-tree build time and memory. Serial over receivers, so the numbers compare per-core cost.
// MANYLIGHT_BENCH_LC_SCENE overrides the scene.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>

#include "bench_scene.h"
#include "io/loaders.h"
#include "manylight/evaluate/brute_force.h"
#include "manylight/evaluate/lightcuts.h"
#include "manylight/evaluate/stochastic_lightcuts.h"
#include "manylight/generate/random_walk.h"
#include "manylight/kernel/point_vpl.h"
#include "manylight/pixel_receiver.h"
#include "render/stats.h"

using namespace ml;

namespace {

const Scene& lc_scene() {
  static std::unique_ptr<Scene> scene = bench::load_bench_scene("MANYLIGHT_BENCH_LC_SCENE", 32, 18);
  return *scene;
}

const std::vector<Receiver>& lc_receivers() {
  static std::vector<Receiver> receivers = [] {
    const Scene& s = lc_scene();
    std::vector<Receiver> out;
    for (int y = 0; y < s.film.height; ++y)
      for (int x = 0; x < s.film.width; ++x) {
        Receiver r;
        if (pixel_centre_receiver(s, x, y, r)) out.push_back(r);
      }
    return out;
  }();
  return receivers;
}

// Direct light as VPLs (area -> oriented, environment -> directional, delta -> LightRef) plus
// indirect: the VPL set Lightcuts is meant for.
const VPLSet& lc_vpls(size_t n) {
  static std::mutex mutex;
  static std::map<size_t, VPLSet> sets;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = sets.find(n);
  if (it == sets.end()) {
    RandomWalkOptions o;
    o.target_vpls = n;
    o.direct_as_vpls = true;
    o.seed = 17;
    uint64_t rays = 0;
    it = sets.emplace(n, generate_random_walk_vpls(lc_scene(), o, rays)).first;
  }
  return it->second;
}

void shade_all(benchmark::State& state, const VPLEvaluator& ev, const VPLSet& set) {
  const Scene& s = lc_scene();
  const std::vector<Receiver>& receivers = lc_receivers();
  PointVPLKernel k(kInfinity, kInfinity);
  k.prepare(s, set);
  EvalScratch scratch;
  ShadeCounts c;
  uint64_t shaded = 0;
  double seconds = 0;
  for (auto _ : state) {
    Timer t;
    RGB sum;
    for (const Receiver& r : receivers) sum += ev.shade(s, r, set, k, scratch, c);
    benchmark::DoNotOptimize(sum);
    seconds += t.seconds();
    shaded += receivers.size();
  }
  state.counters["vpls"] = double(set.size());
  state.counters["receivers"] = double(receivers.size());
  state.counters["us_per_receiver"] = seconds * 1e6 / double(shaded);
  state.counters["shadow_rays_per_receiver"] = double(c.shadow_rays) / double(shaded);
  // The cost of one item of work: a light (brute force) or a node of the final cut (cut-based
  // evaluators), what a speed-up is the ratio of, times the ratio of their counts.
  const double ns = seconds * 1e9;
  if (c.cut_size) {
    state.counters["avg_cut_size"] = double(c.cut_size) / double(shaded);
    state.counters["max_cut_size"] = double(c.max_cut_size);
    state.counters["ns_per_cut_node"] = ns / double(c.cut_size);
  } else {
    state.counters["ns_per_light"] = ns / (double(shaded) * double(set.size()));
  }
}

void BM_BruteForceShade(benchmark::State& state) {
  BruteForceEvaluator bf;
  shade_all(state, bf, lc_vpls(size_t(state.range(0))));
}

void BM_LightcutsShade(benchmark::State& state) {
  const VPLSet& set = lc_vpls(size_t(state.range(0)));
  LightcutsEvaluator lc(LightcutsOptions{});
  lc.prepare(lc_scene(), set);
  shade_all(state, lc, set);
  state.counters["tree_build_ms"] = lc.tree().stats().build_seconds * 1e3;
  state.counters["directional_lights"] = double(lc.tree().stats().lights_per_kind[size_t(LightTreeKind::Directional)]);
}

void BM_StochasticLightcutsShade(benchmark::State& state) {
  const VPLSet& set = lc_vpls(size_t(state.range(0)));
  StochasticLightcutsEvaluator slc(StochasticLightcutsOptions{});
  slc.prepare(lc_scene(), set);
  shade_all(state, slc, set);
}

void BM_LightTreeBuild(benchmark::State& state) {
  const VPLSet& set = lc_vpls(size_t(state.range(0)));
  LightTree tree;
  uint64_t seed = 0;
  for (auto _ : state) {
    tree.build(lc_scene(), set, ++seed);
    benchmark::DoNotOptimize(tree.node_count());
  }
  state.counters["vpls"] = double(set.size());
  state.counters["nodes"] = double(tree.node_count());
  state.counters["bytes_per_light"] = tree.stats().bytes_per_light();
  state.counters["MB"] = double(tree.stats().bytes) / 1e6;
}

}  // namespace

BENCHMARK(BM_BruteForceShade)->Arg(1000)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_LightcutsShade)->Arg(1000)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_StochasticLightcutsShade)->Arg(1000)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_LightTreeBuild)->Arg(1000)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
