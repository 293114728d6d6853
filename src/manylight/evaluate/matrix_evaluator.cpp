#include "manylight/evaluate/matrix_evaluator.h"

namespace ml {

void MatrixEvaluator::shade_image(const Scene& scene, const ImageGrid& grid, const VPLSet& vpls,
                                  const VPLKernel& kernel, const ImageSample& sample, std::vector<RGB>& out,
                                  ShadeCounts& counts, RenderStats& stats) {
  // The rows of this sample index, in pixel order.
  ImageReceivers rec;
  rec.width = grid.width;
  rec.height = grid.height;
  std::vector<uint32_t> slot;
  for (size_t p = 0; p < grid.size(); ++p)
    if (grid.valid[p]) {
      rec.receivers.push_back(grid.receivers[p]);
      rec.pixel.push_back(grid.film[p]);
      slot.push_back(uint32_t(p));
    }
  std::vector<RGB> light;
  shade_all(scene, rec, vpls, kernel, sample.seed, light, counts, stats);
  out.assign(grid.size(), RGB(0.f));
  for (size_t k = 0; k < slot.size(); ++k) out[slot[k]] = light[k];
}

}  // namespace ml
