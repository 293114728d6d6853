// A farm part: what `manylight render --pixel-bounds x0,x1,y0,y1 --passes-range a:b -o part.exr`
// writes, and `manylight merge` reads. An OpenEXR file whose display window is the whole film
// and whose data window is the part's pixel bounds, with
//   R, G, B (FLOAT)                the part's own mean, for viewing;
// for a part of passes 0:b, the film's exact state after pass b-1:
//   sum.R.hi, sum.R.lo, ... B      (UINT) the high and low 32 bits of each double sum;
//   sum.n                          (UINT) samples per pixel;
// for a part of passes a:b with a > 0, what each pass adds (the Film's sums are in pass order,
// so later passes must be added one by one to be exact, pass_delta.h):
//   pass.NNNNN.R, .G, .B (FLOAT), pass.NNNNN.n (UINT) for every pass NNNNN in a..b-1;
// and string attributes manylight.part ("1"), manylight.fingerprint (16 hex digits: the scene
// file and every option that changes a pass, as --checkpoint's), manylight.method,
// manylight.passes ("a:b"), manylight.total_passes and manylight.total_spp (the whole job's).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "render/film.h"
#include "render/pass_delta.h"
#include "render/pixel_bounds.h"

namespace ml {

struct RenderPart {
  uint64_t fingerprint = 0;
  std::string method;
  int width = 0, height = 0;  // the whole film
  PixelBounds bounds;
  int pass_begin = 0, pass_end = 0;  // passes [pass_begin, pass_end)
  int total_passes = 0, total_spp = 0;
  std::vector<Film::Pixel> sums;  // pass_begin == 0: over bounds, row-major
  std::vector<PassDelta> layers;  // pass_begin > 0: one per pass, over bounds
};

// A part of passes a:b with a > 0 holds (b - a) x pixels deltas of 16 bytes (2^30: 16 GiB).
inline constexpr double kMaxPartPixelPasses = double(1ull << 30);

void write_part(AtomicFile& file, const RenderPart& part);
// Throws ml::Error naming the file when it is not a manylight part or is inconsistent.
RenderPart read_part(const std::string& path);

}  // namespace ml
