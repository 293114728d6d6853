// Per-pixel sample sums of one whole-image pass (the IR passes that shade every receiver of
// an image at once: reconstruction cuts, matrix evaluators, local compensation), with the
// Film's rule for rejecting invalid samples, added to the film at the end.
#pragma once
#include <cstdint>
#include <vector>

#include "render/film.h"
#include "render/stats.h"

namespace ml {

class ImageSampleSums {
 public:
  ImageSampleSums(int width, int height)
      : width_(width), sum_(size_t(width) * size_t(height)), n_(size_t(width) * size_t(height), 0) {}
  // One camera sample of pixel p (row-major); counted in `counts`, rejected when invalid.
  void add(size_t p, const RGB& sample, LocalCounts& counts) {
    ++counts.samples;
    if (Film::is_valid_sample(sample)) {
      sum_[p] += sample;
      ++n_[p];
    } else {
      ++counts.rejected;
    }
  }
  void add_to(Film& film) const {
    for (size_t p = 0; p < sum_.size(); ++p) film.add_sum(int(p % size_t(width_)), int(p / size_t(width_)), sum_[p], n_[p]);
  }

 private:
  int width_;
  std::vector<RGB> sum_;
  std::vector<uint32_t> n_;
};

}  // namespace ml
