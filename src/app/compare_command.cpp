// `manylight compare image reference [--error-image err.png] [--regions regions.exr]`: relMSE,
// RMSE and MAE on one line, in a fixed key=value form that scripts (bench/bench_table.py) grep
// for; with --regions (`manylight regions`), also the relMSE over the corner and glossy pixels.
#include "app/compare_command.h"

#include <cstdio>

#include <fmt/format.h>

#include "core/error.h"
#include "core/image.h"

namespace ml {

int run_compare(const std::string& image, const std::string& reference, const std::string& error_image_path,
                const std::string& regions_path) {
  try {
    const Image img = read_image(image);
    const Image ref = read_image(reference);
    ImageErrors e;
    try {
      e = compare_images(img, ref);
    } catch (const Error& err) {
      // compare_images does not know the file names; the user needs them.
      fail("comparing '{}' with reference '{}': {}", image, reference, err.what());
    }
    // %.6e keeps enough digits to tell converging renders apart (relMSE spans 1e-6..1).
    std::string regions;
    if (!regions_path.empty()) {
      const Image masks = read_image(regions_path);
      try {
        const ImageErrors c = compare_images_masked(img, ref, masks, 0), g = compare_images_masked(img, ref, masks, 1);
        regions = fmt::format(" relmse_corner={:.6e} corner_pixels={} relmse_glossy={:.6e} glossy_pixels={}", c.rel_mse,
                              c.pixels, g.rel_mse, g.pixels);
      } catch (const Error& err) {
        fail("comparing '{}' with reference '{}' in the regions of '{}': {}", image, reference, regions_path, err.what());
      }
    }
    fmt::print("relmse={:.6e} rmse={:.6e} mae={:.6e}{}\n", e.rel_mse, e.rmse, e.mae, regions);
    std::fflush(stdout);
    if (e.nonfinite_pixels > 0)
      fmt::print(stderr, "manylight: warning: '{}' has {} pixels with NaN or infinite values (each scored as a "
                         "relative error of 1)\n", image, e.nonfinite_pixels);
    if (!error_image_path.empty()) write_image(error_image_path, relative_error_image(img, ref));
    return 0;
  } catch (const Error& err) {
    fmt::print(stderr, "manylight: error: {}\n", err.what());
    return 1;
  }
}

}  // namespace ml
