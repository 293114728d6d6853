// The pieces of matrix row-column sampling (Hašan, Pellacini, Bala 2007; §6.3) that MRCS and
// LightSlice (§6.4) share: choosing rows, the reduced matrix R (chosen rows x every VPL,
// visibility included), the two-phase column clustering by the paper's cost metric, and
// rendering receivers with one representative per cluster.
//
// Columns of R are 3r-vectors (r rows, RGB): a column's norm alpha_j is the L2 norm over all
// three channels jointly, as in the paper, and representatives get one scalar weight.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "core/rng.h"
#include "manylight/evaluate/matrix_evaluator.h"

namespace ml {

// Row-major: row i is cols RGB triples at data[i * 3 * cols] (each row is computed, and
// each slice of LightSlice read, as one contiguous block).
struct ReducedMatrix {
  size_t rows = 0, cols = 0;
  std::vector<float> data;
  const float* row(size_t i) const { return data.data() + i * 3 * cols; }
  float* row(size_t i) { return data.data() + i * 3 * cols; }
  RGB entry(size_t i, size_t j) const {
    const float* c = row(i) + 3 * j;
    return RGB(c[0], c[1], c[2]);
  }
};

// The random streams of MRCS and LightSlice for one shade_all() seed: matrix_rng for row choice
// and the global clustering, cluster_rng(seed, s) for the refinement and representatives of
// LightSlice's slice s (MRCS's one cut is s = 0). LightSlice with one slice and no
// refinement therefore draws exactly what MRCS with one row does, and slices can be refined
// in parallel without depending on the thread count.
inline PCG32 matrix_rng(uint64_t seed) { return PCG32(hash_combine(seed, 0x6d726373u), seed); }
inline PCG32 cluster_rng(uint64_t seed, uint64_t slice) { return PCG32(slice, hash_combine(seed, 0x72657073u)); }

// Up to `count` receivers stratified over the image: the film is cut into about `count` equal
// cells and one receiver is drawn at random from each cell that has any (the paper picks rows
// on a regular grid with a random jitter). count >= rec.size() returns every receiver.
std::vector<uint32_t> select_rows(const ImageReceivers& rec, size_t count, PCG32& rng);

// R(i, j) = the kernel's bounded value of VPL j at receivers[rows[i]] times its visibility
// (batched shadow rays), rows in parallel. Refuses (ml::Error) a matrix over 2^28 floats (1 GiB).
ReducedMatrix compute_reduced_matrix(const Scene& scene, const std::vector<Receiver>& receivers,
                                     std::span<const uint32_t> rows, const VPLSet& vpls, const VPLKernel& kernel,
                                     ShadeCounts& counts);

using Cluster = std::vector<uint32_t>;  // column (VPL) indices

// Clustering of the columns of R restricted to a subset of its rows (all rows for MRCS, a
// slice and its neighbours for LightSlice). The cost of a cluster C is the paper's
//   cost(C) = sum over pairs i < j in C of  a_i a_j || r_i / a_i - r_j / a_j ||^2
//           = (sum a_j)^2 - || sum r_j ||^2,
// (r_j the column, a_j its norm), which is what the cluster's one representative costs in
// expected squared error; the second form makes it O(rows) per cluster.
class ColumnClusterer {
 public:
  ColumnClusterer(const ReducedMatrix& R, std::vector<uint32_t> rows);
  size_t dims() const { return 3 * rows_.size(); }
  float norm(uint32_t j) const { return norms_[j]; }
  double cost(const Cluster& c) const;
  // Phase 1 (sampling clustering): `k` columns drawn with probability proportional to their
  // norm, every other column joins the drawn one nearest in the paper's metric. The drawn
  // columns stand for scaled copies r_j / (k p_j), all of one norm, so "nearest" is the
  // smallest angle. Zero columns (no energy at any row) form one cluster of their own.
  std::vector<Cluster> sampling_clustering(size_t k, PCG32& rng) const;
  // Phase 2 (top-down refinement): splits the cluster of highest cost (ties: the largest)
  // until there are `target` clusters or none can be split. A split projects the normalised
  // columns onto the line through two members drawn by norm and cuts the sorted order where
  // cost(left) + cost(right) is least (the paper's random-line split).
  void refine(std::vector<Cluster>& clusters, size_t target, PCG32& rng) const;
  // Both phases: c clusters (every column alone when c >= cols), c/2 of them by sampling.
  std::vector<Cluster> cluster(size_t c, PCG32& rng) const;

 private:
  void split(const Cluster& c, PCG32& rng, Cluster& left, Cluster& right) const;
  const float* column(uint32_t j) const { return cols_.data() + size_t(j) * dims(); }
  const ReducedMatrix& R_;
  std::vector<uint32_t> rows_;
  std::vector<float> cols_;  // the restricted columns, contiguous
  std::vector<float> norms_;
};

struct Representative {
  uint32_t vpl = 0;
  float weight = 1.f;  // (sum of the cluster's norms) / (the representative's norm)
};

// One representative per cluster, drawn with probability proportional to its norm under
// `clusterer` (uniformly, weight = cluster size, when the whole cluster has zero norm): an
// unbiased estimate of the cluster's sum for every row.
std::vector<Representative> pick_representatives(const std::vector<Cluster>& clusters,
                                                 const ColumnClusterer& clusterer, PCG32& rng);

// out[targets[k]] = sum over representatives of weight * value * visibility at
// receivers[targets[k]], receivers in parallel with batched shadow rays.
void shade_representatives(const Scene& scene, const std::vector<Receiver>& receivers,
                           std::span<const uint32_t> targets, std::span<const Representative> reps,
                           const VPLSet& vpls, const VPLKernel& kernel, std::vector<RGB>& out, ShadeCounts& counts);

}  // namespace ml
