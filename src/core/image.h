// A float RGB image and the file formats of the project: OpenEXR (primary), PFM, PNG
// (tone-mapped sRGB) for output; EXR, PFM, PNG, JPEG, HDR, TGA for input.
#pragma once
#include <string>
#include <vector>

#include "core/color.h"

namespace ml {

struct Image {
  int width = 0, height = 0;
  std::vector<RGB> pixels;  // row-major, row 0 at the top
  Image() = default;
  Image(int w, int h) : width(w), height(h), pixels(size_t(w) * size_t(h)) {}
  RGB& at(int x, int y) { return pixels[size_t(y) * width + x]; }
  const RGB& at(int x, int y) const { return pixels[size_t(y) * width + x]; }
  RGB mean() const;
};

// Format by extension (.exr, .pfm, .png; .jpg/.jpeg/.hdr/.tga for reading only). Throws
// ml::Error naming the file on any problem. Colour 8-bit inputs are decoded from sRGB to
// linear when srgb_8bit is true (Mitsuba's default for colour bitmaps).
Image read_image(const std::string& path, bool srgb_8bit = true);
// Writes to a temporary file beside `path` and renames it, so a failed or interrupted
// write never leaves a partial image. PNG: linear -> sRGB, clipped to [0,1], times 2^exposure.
void write_image(const std::string& path, const Image& img, float exposure = 0.f);
// Refuses an output path that cannot be written (unknown extension, missing or unwritable
// folder) before any work is done.
void check_image_output(const std::string& path);
class AtomicFile;
// The image as PNG bytes (sRGB, clipped, times 2^exposure); `what` names it in errors.
std::vector<unsigned char> encode_png(const std::string& what, const Image& img, float exposure = 0.f);
// The image encoded by file.target()'s extension into the atomic file (not yet committed).
void write_image_to(AtomicFile& file, const Image& img, float exposure = 0.f);

// Image comparison as DESIGN.md defines it.
struct ImageErrors {
  double rel_mse = 0;  // mean over pixels and channels of (a-r)^2 / (r^2 + 0.01)
  double rmse = 0;
  double mae = 0;
  size_t pixels = 0;  // how many pixels were compared
  size_t nonfinite_pixels = 0;  // of those, with a NaN or infinite channel in the image (scored as error 1)
};
ImageErrors compare_images(const Image& img, const Image& ref);  // throws on a size mismatch
// The same over the pixels whose `channel` (0-2) of `mask` is above 0.5 (a region of
// render/regions.h); all zero when the mask selects no pixel. Throws on a size mismatch.
ImageErrors compare_images_masked(const Image& img, const Image& ref, const Image& mask, int channel);
// False-colour per-pixel relative squared error (log scale), for looking at where two images differ.
Image relative_error_image(const Image& img, const Image& ref);

}  // namespace ml
