#include "manylight/evaluate/evaluator.h"

#include "core/error.h"

namespace ml {

RGB VPLEvaluator::shade(const Scene&, const Receiver&, const VPLSet&, const VPLKernel&, EvalScratch&,
                        ShadeCounts&) const {
  fail("{} shades {}, not one receiver alone", to_string(), scope_name(scope()));
}

RGB VPLEvaluator::shade_group(const Scene&, const std::vector<GatherSample>&, const VPLSet&, const VPLKernel&,
                              ShadeCounts&) const {
  fail("{} shades {}, not a pixel's samples", to_string(), scope_name(scope()));
}

void VPLEvaluator::shade_image(const Scene&, const ImageGrid&, const VPLSet&, const VPLKernel&, const ImageSample&,
                               std::vector<RGB>&, ShadeCounts&, RenderStats&) {
  fail("{} shades {}, not the whole image", to_string(), scope_name(scope()));
}

}  // namespace ml
