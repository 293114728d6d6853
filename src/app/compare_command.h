// `manylight compare`: error of an image against a reference (DESIGN.md, "Correctness habits").
#pragma once
#include <string>

namespace ml {

// Reads both images, prints one machine-greppable line to stdout,
//   relmse=<v> rmse=<v> mae=<v>
// (followed, when regions_path names a `manylight regions` image, by
//   relmse_corner=<v> corner_pixels=<n> relmse_glossy=<v> glossy_pixels=<n>)
// and writes the false-colour relative-error image when error_image_path is not empty.
// Returns the process exit status: 0, or 1 after printing "manylight: error: <message>" to
// stderr when a file cannot be read or written or the sizes differ.
int run_compare(const std::string& image, const std::string& reference, const std::string& error_image_path,
                const std::string& regions_path = "");

}  // namespace ml
