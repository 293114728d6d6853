// The receivers of one sample index of a pass for every pixel of the image (row-major): what
// the receiver pass hands to the evaluators and compensations that look at the whole image
// (reconstruction cuts, MRCS, LightSlice, importance caching, screen-space and local
// compensation) instead of one receiver at a time.
#pragma once
#include <cstdint>
#include <vector>

#include "render/receiver.h"

namespace ml {

// How an evaluator takes its receivers from the receiver pass (receiver_pass.h).
enum class EvalScope { Receiver, PixelGroup, Image };
inline const char* scope_name(EvalScope s) {
  switch (s) {
    case EvalScope::Receiver: return "one receiver at a time";
    case EvalScope::PixelGroup: return "a pixel's receiver samples together";
    case EvalScope::Image: return "the whole image at once";
  }
  return "?";
}

// One sample index of a pass, for what shades or compensates the whole image.
struct ImageSample {
  uint64_t seed = 0;          // hash of (render seed, pass, sample index): drives every random choice
  bool first_of_pass = true;  // the pass's first sample index (reconstruction cuts place samples there)
};

struct ImageGrid {
  int width = 0, height = 0;
  std::vector<Receiver> receivers;  // receivers[p] is meaningful where valid[p]
  std::vector<uint8_t> valid;       // 1: the camera path of pixel p reached a shadeable surface
  std::vector<Vec2> film;           // film position of the sample, in pixels
  std::vector<Ray> rays;            // the camera ray of the sample
  size_t size() const { return receivers.size(); }
  void resize(int w, int h) {
    width = w;
    height = h;
    const size_t n = size_t(w) * size_t(h);
    receivers.resize(n);
    valid.assign(n, 0);
    film.resize(n);
    rays.resize(n);
  }
};

}  // namespace ml
