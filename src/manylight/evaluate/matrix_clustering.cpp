#include "manylight/evaluate/matrix_clustering.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>
#include <tuple>

#include "core/error.h"
#include "core/parallel.h"

namespace ml {

namespace {
constexpr size_t kBatch = 256;

// Eight independent partial sums, so the compiler vectorises the loop without -ffast-math
// (a single float accumulator pins the summation order).
float dot(const float* a, const float* b, size_t d) {
  float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  size_t t = 0;
  for (; t + 8 <= d; t += 8)
    for (size_t l = 0; l < 8; ++l) acc[l] += a[t + l] * b[t + l];
  float s = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
  for (; t < d; ++t) s += a[t] * b[t];
  return s;
}
}  // namespace

std::vector<uint32_t> select_rows(const ImageReceivers& rec, size_t count, PCG32& rng) {
  const size_t n = rec.size();
  if (rec.pixel.size() != n)
    fail("select_rows: {} receivers but {} film positions (ImageReceivers must pair them)", n, rec.pixel.size());
  std::vector<uint32_t> rows;
  if (count >= n) {
    rows.resize(n);
    std::iota(rows.begin(), rows.end(), 0u);
    return rows;
  }
  if (count == 0) return rows;
  // A grid of about `count` cells with the image's aspect ratio.
  const double w = std::max(1, rec.width), h = std::max(1, rec.height);
  size_t gx = std::max<size_t>(1, size_t(std::lround(std::sqrt(double(count) * w / h))));
  gx = std::min(gx, count);
  size_t gy = std::max<size_t>(1, count / gx);
  std::vector<std::vector<uint32_t>> cells(gx * gy);
  for (size_t i = 0; i < n; ++i) {
    size_t cx = std::min(gx - 1, size_t(std::max(0.0, double(rec.pixel[i].x) / w * double(gx))));
    size_t cy = std::min(gy - 1, size_t(std::max(0.0, double(rec.pixel[i].y) / h * double(gy))));
    cells[cy * gx + cx].push_back(uint32_t(i));
  }
  for (const auto& cell : cells)
    if (!cell.empty()) rows.push_back(cell[rng.next_bounded(uint32_t(cell.size()))]);
  return rows;
}

ReducedMatrix compute_reduced_matrix(const Scene& scene, const std::vector<Receiver>& receivers,
                                     std::span<const uint32_t> rows, const VPLSet& vpls, const VPLKernel& kernel,
                                     ShadeCounts& counts) {
  ReducedMatrix R;
  R.rows = rows.size();
  R.cols = vpls.size();
  if (double(R.rows) * double(R.cols) * 3.0 > double(1u << 28))
    fail("reduced matrix of {} rows x {} VPLs is too large: lower 'rows' (or the VPL count)", R.rows, R.cols);
  R.data.assign(R.rows * R.cols * 3, 0.f);
  std::vector<uint64_t> rays(R.rows, 0);
  parallel_for(R.rows, 1, [&](size_t i0, size_t i1) {
    std::vector<PackedRay> packed(kBatch);
    std::vector<RGB> values(kBatch);
    std::vector<uint32_t> index(kBatch);
    for (size_t i = i0; i < i1; ++i) {
      const Receiver& r = receivers[rows[i]];
      for (size_t start = 0; start < R.cols; start += kBatch) {
        const size_t end = std::min(R.cols, start + kBatch);
        size_t m = 0;
        for (size_t j = start; j < end; ++j) {
          KernelEval e = kernel.eval_index(scene, r, vpls, j);
          if (!e.valid()) continue;
          packed[m].set(e.shadow);
          values[m] = e.value;
          index[m++] = uint32_t(j);
        }
        if (m == 0) continue;
        scene.accel().occluded_packed(std::span<PackedRay>(packed.data(), m));
        rays[i] += m;
        for (size_t k = 0; k < m; ++k) {
          if (packed[k].occluded()) continue;
          float* c = R.row(i) + 3 * size_t(index[k]);
          c[0] = values[k].r;
          c[1] = values[k].g;
          c[2] = values[k].b;
        }
      }
    }
  });
  for (uint64_t v : rays) counts.shadow_rays += v;
  return R;
}

ColumnClusterer::ColumnClusterer(const ReducedMatrix& R, std::vector<uint32_t> rows) : R_(R), rows_(std::move(rows)) {
  if (rows_.empty()) {
    rows_.resize(R.rows);
    std::iota(rows_.begin(), rows_.end(), 0u);
  }
  for (uint32_t i : rows_)
    if (i >= R.rows) fail("ColumnClusterer: row {} out of range (matrix has {} rows)", i, R.rows);
  // A compact column-major copy of the restricted matrix, so that the hot loops read each
  // column contiguously; copied in blocks of columns that stay in cache.
  const size_t d = dims();
  cols_.resize(R.cols * d);
  norms_.resize(R.cols);
  constexpr size_t kBlock = 64;
  parallel_for(R.cols, kBlock, [&](size_t j0, size_t j1) {
    for (size_t k = 0; k < rows_.size(); ++k) {
      const float* src = R.row(rows_[k]);
      for (size_t j = j0; j < j1; ++j)
        for (size_t ch = 0; ch < 3; ++ch) cols_[j * d + 3 * k + ch] = src[3 * j + ch];
    }
    for (size_t j = j0; j < j1; ++j) {
      double sq = 0;
      for (size_t t = 0; t < d; ++t) sq += double(cols_[j * d + t]) * double(cols_[j * d + t]);
      norms_[j] = float(std::sqrt(sq));
    }
  });
}

double ColumnClusterer::cost(const Cluster& c) const {
  const size_t d = dims();
  std::vector<double> sum(d, 0.0);
  double a = 0;
  for (uint32_t j : c) {
    a += norms_[j];
    const float* col = column(j);
    for (size_t k = 0; k < d; ++k) sum[k] += col[k];
  }
  double s2 = 0;
  for (double v : sum) s2 += v * v;
  return std::max(0.0, a * a - s2);
}

std::vector<Cluster> ColumnClusterer::sampling_clustering(size_t k, PCG32& rng) const {
  const size_t n = R_.cols, d = dims();
  std::vector<Cluster> out;
  if (n == 0) return out;
  std::vector<double> cdf(n);
  double total = 0;
  for (size_t j = 0; j < n; ++j) cdf[j] = total += norms_[j];
  if (!(total > 0) || k == 0) {
    out.emplace_back(n);
    std::iota(out[0].begin(), out[0].end(), 0u);
    return out;
  }
  std::vector<uint32_t> centers;
  for (size_t s = 0; s < k; ++s) {
    double u = double(rng.next_float()) * total;
    size_t j = size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
    j = std::min(j, n - 1);
    while (norms_[j] == 0.f && j > 0) --j;  // u landed on a flat stretch of the cdf
    centers.push_back(uint32_t(j));
  }
  std::sort(centers.begin(), centers.end());
  centers.erase(std::unique(centers.begin(), centers.end()), centers.end());
  const size_t kc = centers.size();
  std::vector<float> unit(kc * d);
  for (size_t c = 0; c < kc; ++c) {
    const float* col = column(centers[c]);
    const float inv = 1.f / norms_[centers[c]];
    for (size_t t = 0; t < d; ++t) unit[c * d + t] = col[t] * inv;
  }
  // Largest cosine to a centre = smallest a_j a' ||r_j/a_j - u_c||^2 with a' equal for all.
  constexpr uint32_t kZero = ~0u;
  std::vector<uint32_t> assign(n, kZero);
  parallel_for(n, 64, [&](size_t j0, size_t j1) {
    for (size_t j = j0; j < j1; ++j) {
      if (norms_[j] == 0.f) continue;
      const float* col = column(j);
      float best = -kInfinity;
      uint32_t arg = 0;
      for (size_t c = 0; c < kc; ++c) {
        const float cosine = dot(col, unit.data() + c * d, d);
        if (cosine > best) best = cosine, arg = uint32_t(c);
      }
      assign[j] = arg;
    }
  });
  out.resize(kc);
  Cluster zero;
  for (size_t j = 0; j < n; ++j) {
    if (assign[j] == kZero) zero.push_back(uint32_t(j));
    else out[assign[j]].push_back(uint32_t(j));
  }
  if (!zero.empty()) out.push_back(std::move(zero));
  return out;
}

void ColumnClusterer::split(const Cluster& c, PCG32& rng, Cluster& left, Cluster& right) const {
  const size_t m = c.size(), d = dims();
  auto halve = [&] {
    left.assign(c.begin(), c.begin() + ptrdiff_t(m / 2));
    right.assign(c.begin() + ptrdiff_t(m / 2), c.end());
  };
  double total = 0;
  for (uint32_t j : c) total += norms_[j];
  if (!(total > 0)) return halve();
  auto draw = [&] {
    double u = double(rng.next_float()) * total, acc = 0;
    for (uint32_t j : c) {
      acc += norms_[j];
      if (u < acc && norms_[j] > 0.f) return j;
    }
    for (size_t k = m; k-- > 0;)
      if (norms_[c[k]] > 0.f) return c[k];
    return c[0];
  };
  // The line through two members drawn by norm, in the space of normalised columns.
  std::vector<float> dir(d, 0.f);
  double dir2 = 0;
  for (int attempt = 0; attempt < 8 && !(dir2 > 1e-12); ++attempt) {
    uint32_t a = draw(), b = draw();
    if (a == b) continue;
    const float *ca = column(a), *cb = column(b);
    const float ia = 1.f / norms_[a], ib = 1.f / norms_[b];
    dir2 = 0;
    for (size_t t = 0; t < d; ++t) {
      dir[t] = ca[t] * ia - cb[t] * ib;
      dir2 += double(dir[t]) * double(dir[t]);
    }
  }
  if (!(dir2 > 1e-12)) {
    // Every drawn pair points the same way: fall back to a Gaussian random direction.
    for (size_t t = 0; t < d; ++t) {
      float u1 = std::max(rng.next_float(), 1e-7f), u2 = rng.next_float();
      dir[t] = std::sqrt(-2.f * std::log(u1)) * std::cos(2.f * kPi * u2);
    }
  }
  std::vector<std::pair<float, uint32_t>> proj(m);
  for (size_t k = 0; k < m; ++k) {
    const uint32_t j = c[k];
    float t = 0.f;
    if (norms_[j] > 0.f) {
      t = dot(column(j), dir.data(), d) / norms_[j];
    }
    proj[k] = {t, j};
  }
  std::sort(proj.begin(), proj.end());
  // Sweep the cut: cost(prefix) + cost(suffix) with running sums (suffix = total - prefix).
  std::vector<double> all(d, 0.0), pre(d, 0.0);
  for (uint32_t j : c) {
    const float* col = column(j);
    for (size_t q = 0; q < d; ++q) all[q] += col[q];
  }
  double a_pre = 0, best = kInfinity;
  size_t best_k = m / 2;
  for (size_t k = 0; k + 1 < m; ++k) {
    const uint32_t j = proj[k].second;
    a_pre += norms_[j];
    const float* col = column(j);
    double s_pre = 0, s_suf = 0;
    for (size_t q = 0; q < d; ++q) {
      pre[q] += col[q];
      const double r = all[q] - pre[q];
      s_pre += pre[q] * pre[q];
      s_suf += r * r;
    }
    const double a_suf = total - a_pre;
    const double cost = std::max(0.0, a_pre * a_pre - s_pre) + std::max(0.0, a_suf * a_suf - s_suf);
    if (cost < best) best = cost, best_k = k + 1;
  }
  left.clear();
  right.clear();
  for (size_t k = 0; k < m; ++k) (k < best_k ? left : right).push_back(proj[k].second);
}

void ColumnClusterer::refine(std::vector<Cluster>& clusters, size_t target, PCG32& rng) const {
  using Item = std::tuple<double, size_t, size_t>;  // cost, size, index
  std::priority_queue<Item> queue;
  for (size_t i = 0; i < clusters.size(); ++i)
    if (clusters[i].size() > 1) queue.emplace(cost(clusters[i]), clusters[i].size(), i);
  while (clusters.size() < target && !queue.empty()) {
    const size_t i = std::get<2>(queue.top());
    queue.pop();
    Cluster left, right;
    split(clusters[i], rng, left, right);
    clusters[i] = std::move(left);
    clusters.push_back(std::move(right));
    for (size_t k : {i, clusters.size() - 1})
      if (clusters[k].size() > 1) queue.emplace(cost(clusters[k]), clusters[k].size(), k);
  }
}

std::vector<Cluster> ColumnClusterer::cluster(size_t c, PCG32& rng) const {
  const size_t n = R_.cols;
  std::vector<Cluster> out;
  if (n == 0) return out;
  if (c >= n) {
    for (size_t j = 0; j < n; ++j) out.push_back(Cluster{uint32_t(j)});
    return out;
  }
  if (c <= 1) {
    out.emplace_back(n);
    std::iota(out[0].begin(), out[0].end(), 0u);
    return out;
  }
  // c/2 by sampling leaves at most c/2 + 1 clusters (the zero-norm one), so refinement has
  // room to split the worst.
  out = sampling_clustering(c / 2, rng);
  refine(out, c, rng);
  return out;
}

std::vector<Representative> pick_representatives(const std::vector<Cluster>& clusters,
                                                 const ColumnClusterer& clusterer, PCG32& rng) {
  std::vector<Representative> reps;
  reps.reserve(clusters.size());
  for (const Cluster& c : clusters) {
    if (c.empty()) continue;
    double total = 0;
    for (uint32_t j : c) total += clusterer.norm(j);
    if (!(total > 0)) {
      reps.push_back({c[rng.next_bounded(uint32_t(c.size()))], float(c.size())});
      continue;
    }
    double u = double(rng.next_float()) * total, acc = 0;
    uint32_t pick = c.back();
    for (uint32_t j : c) {
      acc += clusterer.norm(j);
      if (u < acc && clusterer.norm(j) > 0.f) {
        pick = j;
        break;
      }
    }
    while (clusterer.norm(pick) == 0.f) {  // rounding left u past the last non-zero member
      auto it = std::find(c.begin(), c.end(), pick);
      pick = *(it == c.begin() ? c.end() - 1 : it - 1);
    }
    reps.push_back({pick, float(total / double(clusterer.norm(pick)))});
  }
  return reps;
}

void shade_representatives(const Scene& scene, const std::vector<Receiver>& receivers,
                           std::span<const uint32_t> targets, std::span<const Representative> reps,
                           const VPLSet& vpls, const VPLKernel& kernel, std::vector<RGB>& out, ShadeCounts& counts) {
  constexpr size_t kGrain = 16;
  // Fixed blocks of kGrain receivers (TBB's ranges are not aligned to the grain), each with
  // its own counts, summed in block order: the same figures for any thread count.
  const size_t blocks = (targets.size() + kGrain - 1) / kGrain;
  std::vector<ShadeCounts> partial(blocks);
  parallel_for(blocks, 1, [&](size_t k0, size_t k1) {
    std::vector<PackedRay> packed(kBatch);
    std::vector<RGB> values(kBatch);
    std::vector<float> unbounded(kBatch);
    for (size_t block = k0; block < k1; ++block) {
      ShadeCounts& pc = partial[block];
      for (size_t t = block * kGrain; t < std::min(targets.size(), (block + 1) * kGrain); ++t) {
        const Receiver& r = receivers[targets[t]];
        RGB sum;
        for (size_t start = 0; start < reps.size(); start += kBatch) {
          const size_t end = std::min(reps.size(), start + kBatch);
          size_t m = 0;
          for (size_t k = start; k < end; ++k) {
            KernelEval e = kernel.eval_index(scene, r, vpls, reps[k].vpl);
            if (!e.valid()) continue;
            packed[m].set(e.shadow);
            values[m] = e.value * reps[k].weight;
            unbounded[m++] = (e.unbounded * reps[k].weight).luminance();  // as values[m]: equal when unbounded
          }
          if (m == 0) continue;
          scene.accel().occluded_packed(std::span<PackedRay>(packed.data(), m));
          pc.shadow_rays += m;
          for (size_t k = 0; k < m; ++k) {
            if (packed[k].occluded()) continue;
            sum += values[k];
            pc.bounded_luminance += values[k].luminance();
            pc.unbounded_luminance += unbounded[k];
          }
        }
        out[targets[t]] = sum;
        pc.cut_size += reps.size();
        pc.max_cut_size = std::max<uint64_t>(pc.max_cut_size, reps.size());
        ++pc.receivers;
      }
    }
  });
  for (const ShadeCounts& p : partial) counts.add(p);
}

}  // namespace ml
