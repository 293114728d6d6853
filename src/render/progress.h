// A progress bar with ETA on stderr, in the style of pbrt's `[+++   ] (1.2s|3.4s)`.
// Thread-safe and throttled: workers call update() per tile; at most ~10 redraws a second.
#pragma once
#include <mutex>
#include <string>

#include "render/stats.h"

namespace ml {

class ProgressBar {
 public:
  ProgressBar(std::string label, bool enabled);
  ~ProgressBar();
  // fraction in [0, 1] of the whole job.
  void update(double fraction);
  void done();

 private:
  friend void progress_stage(const char* stage);
  void draw(double fraction);
  double last_fraction_ = 0;
  std::string label_;
  bool enabled_;
  bool finished_ = false;
  Timer timer_;
  double last_draw_ = -1;
  std::mutex mutex_;
};

// What the render is doing when it is not shading pixels ("generating VPLs", "building the
// light tree"; nullptr: back to shading), shown on the active bar at once: a long build is
// not silent. `stage` must outlive the call (a literal).
void progress_stage(const char* stage);

}  // namespace ml
