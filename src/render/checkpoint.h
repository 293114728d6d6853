// Checkpoints of a render: the film's per-pixel sums and the pass state after a whole pass, so
// that `--resume` finishes the job. Every pass is a pure function of (scene, options, pass
// index), so a resumed render equals an uninterrupted one bit for bit (a time-limited one
// resumes with the time that was left). The file is written atomically (core/atomic_file.h)
// and carries a fingerprint of the scene and the options; one made with others is refused.
//
// Format (little endian): "MLCKPT01", u64 fingerprint, i32 passes done, i32 spp done, f64
// render seconds spent, i32 width, i32 height, then width x height x (f64 r, g, b, u32 n).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "render/film.h"

namespace ml {

struct Checkpoint {
  uint64_t fingerprint = 0;
  int passes = 0;        // passes done: the next pass's index
  int spp = 0;           // samples per pixel done
  double seconds = 0;    // render time spent so far
  int width = 0, height = 0;
  std::vector<Film::Pixel> pixels;
};

void write_checkpoint(const std::string& path, const Checkpoint& c);
// Throws ml::Error naming the file when it is not a checkpoint, is cut short or damaged.
Checkpoint read_checkpoint(const std::string& path);

// FNV-1a of a text (the fingerprint of a scene and its options).
uint64_t fingerprint_of(const std::string& text);

}  // namespace ml
