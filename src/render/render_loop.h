// Runs an integrator pass after pass: until the requested samples per pixel are done, or with
// a time limit until the budget is spent (equal-time comparisons). Optionally logs the
// relative MSE against a reference image after each pass (pbrt's --mse-reference-image).
#pragma once
#include <string>
#include <vector>

#include "core/image.h"
#include "render/integrator.h"

namespace ml {

struct PassLog {
  int pass;
  int spp;         // samples per pixel so far
  double seconds;  // since the start of rendering
  double rel_mse;  // against the reference, or -1 without one
};

struct RenderOutput {
  Image image;
  std::vector<PassLog> passes;
  bool interrupted = false;  // stopped early by stop_requested() (interrupt.h): fewer passes
};

RenderOutput render_scene(const Scene& scene, Integrator& integrator, const RenderOptions& opt, RenderStats& stats,
                          const Image* reference = nullptr);

}  // namespace ml
