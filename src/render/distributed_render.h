// A render split across MPI ranks and/or restricted to a farm part (--pixel-bounds,
// --passes-range). Rank 0 plans rounds of passes, one pass per rank; when a round has fewer
// passes left than ranks (a single big pass, the end of the job), each pass is split into row
// bands, one per rank (methods whose pixels are independent only). Every rank sends rank 0 the
// delta of its pass or band (pass_delta.h), and rank 0 adds them in pass order: the film,
// hence the image, is bit-identical to a single-process run with the same options, whatever
// the number of ranks. --time-limit is decided by rank 0 between rounds (the pass count is
// agreed); statistics are summed over ranks; the progress bar (rank 0) shows the whole job.
//
// A stop request or a lost rank (mpirun sends SIGTERM to every rank when one dies) ends the job
// with JobStopped; rank 0 first writes the checkpoint of the rounds it has added, from which
// --resume finishes the job with any number of ranks.
#pragma once
#include <vector>

#include "render/comm.h"
#include "render/pass_delta.h"
#include "render/render_loop.h"

namespace ml {

struct JobSplit {
  PixelBounds bounds;    // empty: the whole film
  int pass_begin = 0;
  int pass_end = -1;     // one past the last pass; -1: until the render is complete
  bool keep_layers = false;  // keep each pass's delta (parts that do not start at pass 0)
};

struct JobResult {
  bool root = false;     // rank 0: the fields below are set
  RenderOutput out;      // the image over the whole film (black outside the bounds)
  std::vector<Film::Pixel> sums;  // the film's sums after the job, whole film
  std::vector<PassDelta> layers;  // with keep_layers: one per pass, over the bounds
  int pass_begin = 0, pass_end = 0;
};

JobResult render_job(const Scene& scene, Integrator& integrator, const RenderOptions& opt, const JobSplit& split,
                     RenderStats& stats, Comm& comm, const Image* reference = nullptr);

// Rows of `b` for band g of `bands` (bands split a pass by rows).
PixelBounds band_of(const PixelBounds& b, int g, int bands);

}  // namespace ml
