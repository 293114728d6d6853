#include "manylight/evaluate/importance_caching.h"

#include <fmt/format.h>

#include <algorithm>
#include <numeric>

#include "core/error.h"
#include "core/parallel.h"
#include "manylight/evaluate/matrix_clustering.h"

namespace ml {

namespace {

constexpr size_t kBatch = 256;

// Normalised cumulative sums of w (uniform when w sums to zero): sampling j by binary search
// has probability cdf[j] - cdf[j - 1] exactly, so the pdf is read back from the same floats.
void build_cdf(const std::vector<float>& w, float* cdf) {
  const size_t n = w.size();
  double total = 0;
  for (float v : w) total += v;
  double acc = 0;
  for (size_t j = 0; j < n; ++j) {
    acc += total > 0 ? double(w[j]) : 1.0;
    cdf[j] = float(acc / (total > 0 ? total : double(n)));
  }
  cdf[n - 1] = 1.f;
}

size_t sample_cdf(const float* cdf, size_t n, float u) {
  size_t j = size_t(std::upper_bound(cdf, cdf + n, u) - cdf);
  return std::min(j, n - 1);
}

float pdf_cdf(const float* cdf, size_t j) { return j == 0 ? cdf[0] : cdf[j] - cdf[j - 1]; }

}  // namespace

ImportanceCachingEvaluator::ImportanceCachingEvaluator(const ImportanceCachingOptions& o) : o_(o) {
  if (o_.caches < 1) fail("importance-caching: caches must be at least 1, not {}", o_.caches);
  if (o_.samples < 1) fail("importance-caching: samples must be at least 1, not {}", o_.samples);
  if (o_.cache_neighbors < 1) fail("importance-caching: cache_neighbors must be at least 1, not {}", o_.cache_neighbors);
}

std::string ImportanceCachingEvaluator::to_string() const {
  return fmt::format("importance caching ({} caches, {} samples per receiver from the {} nearest caches, MIS of "
                     "full / unoccluded / uniform)",
                     o_.caches, o_.samples, o_.cache_neighbors);
}

void ImportanceCachingEvaluator::shade_all(const Scene& scene, const ImageReceivers& rec, const VPLSet& vpls,
                                           const VPLKernel& kernel, uint64_t seed, std::vector<RGB>& out,
                                           ShadeCounts& counts, RenderStats& stats) const {
  out.assign(rec.size(), RGB(0.f));
  const size_t n = vpls.size();
  if (rec.size() == 0 || n == 0) return;
  PCG32 rng(hash_combine(seed, 0x69636163686555u), seed);

  Timer t;
  const std::vector<uint32_t> caches = select_rows(rec, size_t(o_.caches), rng);
  const size_t nc = caches.size();
  if (double(nc) * double(n) * 2.0 > double(1u << 28))
    fail("importance-caching: {} caches x {} VPLs is too large: lower 'caches'", nc, n);
  // Per cache: the F cdf at [2c], the U cdf at [2c + 1], n floats each.
  std::vector<float> cdfs(2 * nc * n);
  std::vector<uint64_t> cache_rays(nc, 0);
  parallel_for(nc, 1, [&](size_t c0, size_t c1) {
    std::vector<PackedRay> packed(kBatch);
    std::vector<uint32_t> index(kBatch);
    std::vector<float> full(n), unocc(n);
    for (size_t c = c0; c < c1; ++c) {
      const Receiver& r = rec.receivers[caches[c]];
      std::fill(full.begin(), full.end(), 0.f);
      std::fill(unocc.begin(), unocc.end(), 0.f);
      for (size_t start = 0; start < n; start += kBatch) {
        const size_t end = std::min(n, start + kBatch);
        size_t m = 0;
        for (size_t j = start; j < end; ++j) {
          KernelEval e = kernel.eval_index(scene, r, vpls, j);
          if (!e.valid()) continue;
          packed[m].set(e.shadow);
          unocc[j] = e.value.luminance();
          index[m++] = uint32_t(j);
        }
        if (m == 0) continue;
        scene.accel().occluded_packed(std::span<PackedRay>(packed.data(), m));
        cache_rays[c] += m;
        for (size_t k = 0; k < m; ++k)
          if (!packed[k].occluded()) full[index[k]] = unocc[index[k]];
      }
      build_cdf(full, cdfs.data() + (2 * c) * n);
      build_cdf(unocc, cdfs.data() + (2 * c + 1) * n);
    }
  });
  for (uint64_t v : cache_rays) counts.shadow_rays += v;
  stats.add_seconds("importance_caching_caches", t.seconds());

  t.reset();
  const float inv_r2 = scene.bounding_radius() > 0.f ? 1.f / (scene.bounding_radius() * scene.bounding_radius()) : 1.f;
  const size_t k = std::min(nc, size_t(o_.cache_neighbors));
  const size_t S = size_t(o_.samples);
  constexpr size_t kGrain = 16;
  // Fixed blocks of kGrain receivers with their own counts (TBB's ranges are not aligned to
  // the grain), summed in block order: the same figures for any thread count.
  const size_t blocks = (rec.size() + kGrain - 1) / kGrain;
  std::vector<ShadeCounts> partial(blocks);
  parallel_for(blocks, 1, [&](size_t k0, size_t k1) {
    std::vector<std::pair<float, uint32_t>> near(nc);
    std::vector<PackedRay> packed(S);
    std::vector<RGB> values(S);
    std::vector<float> unbounded(S);
    for (size_t block = k0; block < k1; ++block) {
      ShadeCounts& pc = partial[block];
      for (size_t i = block * kGrain; i < std::min(rec.size(), (block + 1) * kGrain); ++i) {
        const Receiver& r = rec.receivers[i];
        for (size_t c = 0; c < nc; ++c) {
          const Receiver& q = rec.receivers[caches[c]];
          float d = length_squared(q.si.p - r.si.p) * inv_r2 + (1.f - dot(q.si.shading.n, r.si.shading.n));
          near[c] = {d, uint32_t(c)};
        }
        std::partial_sort(near.begin(), near.begin() + ptrdiff_t(k), near.end());
        // The random numbers of receiver i depend only on (seed, i): thread-count independent.
        PCG32 rr(uint64_t(i), hash_combine(seed, 0x69637276u));
        size_t m = 0;
        for (size_t s = 0; s < S; ++s) {
          const uint32_t strategy = rr.next_bounded(3);
          size_t j;
          if (strategy == 2) {
            j = rr.next_bounded(uint32_t(n));
          } else {
            const size_t c = near[rr.next_bounded(uint32_t(k))].second;
            j = sample_cdf(cdfs.data() + (2 * c + strategy) * n, n, rr.next_float());
          }
          // Balance heuristic over the three strategies = the mixture pdf.
          double pf = 0, pu = 0;
          for (size_t q = 0; q < k; ++q) {
            const size_t c = near[q].second;
            pf += pdf_cdf(cdfs.data() + (2 * c) * n, j);
            pu += pdf_cdf(cdfs.data() + (2 * c + 1) * n, j);
          }
          const double pdf = (pf / double(k) + pu / double(k) + 1.0 / double(n)) / 3.0;
          KernelEval e = kernel.eval_index(scene, r, vpls, j);
          if (!e.valid()) continue;
          const float w = float(1.0 / (pdf * double(S)));
          packed[m].set(e.shadow);
          values[m] = e.value * w;
          unbounded[m++] = (e.unbounded * w).luminance();
        }
        RGB sum;
        if (m > 0) {
          scene.accel().occluded_packed(std::span<PackedRay>(packed.data(), m));
          for (size_t q = 0; q < m; ++q) {
            if (packed[q].occluded()) continue;
            sum += values[q];
            pc.bounded_luminance += values[q].luminance();
            pc.unbounded_luminance += unbounded[q];
          }
        }
        out[i] = sum;
        pc.shadow_rays += m;
        pc.cut_size += S;
        pc.max_cut_size = std::max<uint64_t>(pc.max_cut_size, S);
        ++pc.receivers;
      }
    }
  });
  for (const ShadeCounts& p : partial) counts.add(p);
  stats.add_seconds("importance_caching_render", t.seconds());
  stats.values["importance_caching_caches"] = double(nc);
}

std::vector<StageParam> importance_caching_params() {
  const ImportanceCachingOptions d;
  return {{"caches", fmt::format("{}", d.caches), "cache points with full rows of the matrix"},
          {"samples", fmt::format("{}", d.samples), "VPLs sampled per receiver"},
          {"cache_neighbors", fmt::format("{}", d.cache_neighbors), "nearest caches whose distributions a receiver uses"}};
}

std::unique_ptr<VPLEvaluator> create_importance_caching_evaluator(const ParamSet& p) {
  ImportanceCachingOptions o;
  o.caches = get_count_param(p, "caches", o.caches, 1);
  o.samples = get_count_param(p, "samples", o.samples, 1);
  o.cache_neighbors = get_count_param(p, "cache_neighbors", o.cache_neighbors, 1);
  return std::make_unique<ImportanceCachingEvaluator>(o);
}

}  // namespace ml
