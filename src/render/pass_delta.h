// What one pass adds to the film over some pixels: per pixel the pass's sample sum and count,
// exactly the values Film::add_sum receives (every pass calls it once per pixel). A film that
// adds the deltas of passes 0, 1, 2, ... in that order holds the same doubles, bit for bit, as
// the film a single process renders into: floating-point sums depend on their order, so MPI
// ranks and farm parts send deltas and one place adds them in pass order.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "render/film.h"
#include "render/integrator.h"
#include "render/pass_plan.h"
#include "render/pixel_bounds.h"

namespace ml {

struct PassDelta {
  int pass = 0;
  PixelBounds bounds;
  std::vector<float> rgb;     // 3 per pixel of bounds, row-major
  std::vector<uint32_t> n;    // samples per pixel
  void add_to(Film& film) const;
  size_t bytes() const { return rgb.size() * sizeof(float) + n.size() * sizeof(uint32_t); }
  // Little-endian bytes (pass, bounds, then the arrays), for messages between ranks.
  std::string serialize() const;
  static PassDelta deserialize(const std::string& bytes);  // throws ml::Error if malformed
};

// Renders pass `slot` over `bounds` (non-empty) into a delta.
PassDelta render_pass_delta(const Scene& scene, Integrator& integrator, const RenderOptions& opt, const PassSlot& slot,
                            const PixelBounds& bounds, RenderStats& stats, const ProgressFn& progress);

// Joins a band of rows to the delta of the rows above it (bands split a part by rows).
void append_rows(PassDelta& into, const PassDelta& band);

}  // namespace ml
