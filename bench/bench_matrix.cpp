// Whole-image evaluator benchmarks (issue: matrix methods, §6.3, §6.4, §6.6): time of MRCS
// (300 rows, 1000 clusters), LightSlice (256 slices, 300 -> 600 clusters; also 64 and 1024 slices) and importance
// caching (256 caches, 64 samples) against brute force (Eq. 8) over one VPL set — direct light
// as VPLs plus indirect, 10^4 of them — at the receivers of a 64x36 image of the Sponza atrium
// (pixel centres), with each method's relative RMS error against brute force, shadow rays per
// receiver and the seconds of each phase. All use every thread (the matrix methods are
// parallel inside shade_all; brute force over receivers). MANYLIGHT_BENCH_MATRIX_SCENE
// overrides the scene.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>

#include "core/parallel.h"
#include "bench_scene.h"
#include "io/loaders.h"
#include "manylight/evaluate/brute_force.h"
#include "manylight/evaluate/importance_caching.h"
#include "manylight/evaluate/lightslice.h"
#include "manylight/evaluate/mrcs.h"
#include "manylight/generate/random_walk.h"
#include "manylight/kernel/point_vpl.h"
#include "manylight/pixel_receiver.h"
#include "render/stats.h"

using namespace ml;

namespace {

const Scene& matrix_scene() {
  static std::unique_ptr<Scene> scene = bench::load_bench_scene("MANYLIGHT_BENCH_MATRIX_SCENE", 64, 36);
  return *scene;
}

const ImageReceivers& matrix_receivers() {
  static ImageReceivers rec = [] {
    const Scene& s = matrix_scene();
    ImageReceivers out;
    out.width = s.film.width;
    out.height = s.film.height;
    for (int y = 0; y < s.film.height; ++y)
      for (int x = 0; x < s.film.width; ++x) {
        Receiver r;
        if (!pixel_centre_receiver(s, x, y, r)) continue;
        out.receivers.push_back(r);
        out.pixel.push_back(Vec2(float(x) + 0.5f, float(y) + 0.5f));
      }
    return out;
  }();
  return rec;
}

// One VPL set per size, its prepared kernel and the brute-force image.
struct Setup {
  VPLSet set;
  std::unique_ptr<PointVPLKernel> kernel;
  std::vector<RGB> reference;
};

std::vector<RGB> brute_force(const Scene& s, const ImageReceivers& rec, const VPLSet& set, const VPLKernel& k,
                             ShadeCounts& counts) {
  std::vector<RGB> out(rec.size());
  std::vector<ShadeCounts> per(rec.size());
  BruteForceEvaluator bf;
  parallel_for(rec.size(), 16, [&](size_t b0, size_t b1) {
    EvalScratch scratch;
    for (size_t i = b0; i < b1; ++i) out[i] = bf.shade(s, rec.receivers[i], set, k, scratch, per[i]);
  });
  for (const ShadeCounts& p : per) counts.shadow_rays += p.shadow_rays;
  return out;
}

const Setup& setup(size_t n) {
  static std::mutex mutex;
  static std::map<size_t, Setup> setups;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = setups.find(n);
  if (it == setups.end()) {
    Setup st;
    RandomWalkOptions o;
    o.target_vpls = n;
    o.direct_as_vpls = true;
    o.seed = 17;
    uint64_t rays = 0;
    st.set = generate_random_walk_vpls(matrix_scene(), o, rays);
    st.kernel = std::make_unique<PointVPLKernel>(kInfinity, kInfinity);
    st.kernel->prepare(matrix_scene(), st.set);
    ShadeCounts c;
    st.reference = brute_force(matrix_scene(), matrix_receivers(), st.set, *st.kernel, c);
    it = setups.emplace(n, std::move(st)).first;
  }
  return it->second;
}

double rel_rms(const std::vector<RGB>& a, const std::vector<RGB>& ref) {
  double e = 0, r = 0;
  for (size_t i = 0; i < a.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      double d = double(a[i][c]) - double(ref[i][c]);
      e += d * d;
      r += double(ref[i][c]) * double(ref[i][c]);
    }
  return r > 0 ? std::sqrt(e / r) : 0.0;
}

void run(benchmark::State& state, const MatrixEvaluator& ev) {
  const Setup& st = setup(size_t(state.range(0)));
  const ImageReceivers& rec = matrix_receivers();
  RenderStats stats;
  ShadeCounts c;
  std::vector<RGB> out;
  double err = 0;
  uint64_t seed = 0, iterations = 0;
  for (auto _ : state) {
    ev.shade_all(matrix_scene(), rec, st.set, *st.kernel, ++seed, out, c, stats);
    state.PauseTiming();
    err += rel_rms(out, st.reference);
    ++iterations;
    state.ResumeTiming();
  }
  state.counters["vpls"] = double(st.set.size());
  state.counters["receivers"] = double(rec.size());
  state.counters["rel_rms"] = err / double(iterations);
  state.counters["shadow_rays_per_receiver"] = double(c.shadow_rays) / double(iterations * rec.size());
  for (const auto& [name, s] : stats.seconds) state.counters[name + "_ms"] = s * 1e3 / double(iterations);
}

void BM_MatrixBruteForce(benchmark::State& state) {
  const Setup& st = setup(size_t(state.range(0)));
  const ImageReceivers& rec = matrix_receivers();
  ShadeCounts c;
  uint64_t iterations = 0;
  for (auto _ : state) {
    auto out = brute_force(matrix_scene(), rec, st.set, *st.kernel, c);
    benchmark::DoNotOptimize(out.data());
    ++iterations;
  }
  state.counters["vpls"] = double(st.set.size());
  state.counters["receivers"] = double(rec.size());
  state.counters["shadow_rays_per_receiver"] = double(c.shadow_rays) / double(iterations * rec.size());
}

void BM_Mrcs(benchmark::State& state) { run(state, MrcsEvaluator(MrcsOptions{})); }
void BM_LightSlice(benchmark::State& state) {
  LightSliceOptions o;
  if (state.range(1) > 0) o.slices = int(state.range(1));
  run(state, LightSliceEvaluator(o));
}
void BM_ImportanceCaching(benchmark::State& state) { run(state, ImportanceCachingEvaluator(ImportanceCachingOptions{})); }

}  // namespace

BENCHMARK(BM_MatrixBruteForce)->Arg(10000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Mrcs)->Arg(10000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_LightSlice)->Args({10000, 64})->Args({10000, 256})->Args({10000, 1024})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ImportanceCaching)->Arg(10000)->Unit(benchmark::kMillisecond)->UseRealTime();
