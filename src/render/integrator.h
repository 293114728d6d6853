// The integrator interface. An integrator renders in passes; each pass adds samples to the
// film and must be a pure function of (scene, options, pass index), so that the same seed
// gives the same image bit for bit whatever the thread count. Pass-based rendering is what
// progressive many-light methods need too (a fresh VPL set per pass, §4 of the report).
#pragma once
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/params.h"
#include "core/sampler.h"
#include "render/film.h"
#include "render/pixel_bounds.h"
#include "render/stats.h"
#include "scene/scene.h"

namespace ml {

struct RenderOptions {
  int spp = 16;               // samples per pixel in all
  uint64_t seed = 0;
  // Pixel samples and light paths (core/sampler.h). The command's default is sobol; code that
  // builds RenderOptions itself (the tests) gets independent numbers unless it asks.
  SamplerKind sampler = SamplerKind::Independent;
  double time_limit = 0;      // > 0: keep adding passes until this many seconds are spent
  bool progress = false;      // draw a progress bar on stderr
  // Checkpoints (render/checkpoint.h): written to `checkpoint` every `checkpoint_every`
  // seconds, on a stop request and at the end; `resume` continues one.
  std::string checkpoint;
  double checkpoint_every = 60;
  uint64_t fingerprint = 0;
  const struct Checkpoint* resume = nullptr;
  // Only these pixels are rendered (farm parts, MPI bands); empty: all of them.
  PixelBounds pixel_bounds;
  // For callers that embed the renderer (the Python module): told the render's fraction done
  // (0..1) after each tile, from worker threads; and a stop request of their own, seen like
  // SIGINT (the render ends after the pass it is rendering).
  std::function<void(double)> on_progress;
  const std::atomic<bool>* stop = nullptr;
};

// Called after each finished tile with the fraction of the current pass that is done.
using ProgressFn = std::function<void(double pass_fraction)>;

class Integrator {
 public:
  virtual ~Integrator() = default;
  virtual std::string name() const = 0;
  // Samples per pixel of the whole render, given what was asked for (the scene's sampler or
  // --spp when `explicit_request`). Many-light methods count passes instead (one VPL set each).
  virtual int total_spp(int requested, bool explicit_request) { (void)explicit_request; return requested; }
  // Samples per pixel of pass `pass`, given what is left to render (a pass never exceeds it).
  virtual int pass_spp(int pass, int spp_left) const = 0;
  // Renders samples [first_sample, first_sample + spp) of every pixel into `film`.
  virtual void render_pass(const Scene& scene, const RenderOptions& opt, int pass, int first_sample, int spp,
                           Film& film, RenderStats& stats, const ProgressFn& progress) = 0;
  virtual std::string to_string() const { return name(); }
  // False when a pixel's value depends on other pixels (whole-image evaluators and
  // compensations): such a method cannot render a part of the film on its own.
  virtual bool pixels_independent() const { return true; }
  // The bytes a pass of this integrator allocates on `scene` beyond the scene itself, and what
  // they are for (so a render too big for --memory-limit is refused before it starts).
  virtual double memory_estimate(const Scene& scene, std::string& what) const {
    (void)scene;
    (void)what;
    return 0;
  }
};

// Creates an integrator by name ("path", ...). Reads its parameters from `params` (marking
// them used). Throws ml::Error for an unknown name, listing the known ones.
std::unique_ptr<Integrator> create_integrator(const std::string& name, const ParamSet& params);
std::vector<std::string> integrator_names();

// One row per method in integrators/integrator_table.cpp: name, description, factory, and
// for the many-light presets the stages they choose ("generator x kernel x evaluator x
// compensation, direct"; empty for methods of their own).
struct IntegratorInfo {
  const char* name;
  const char* description;
  std::function<std::unique_ptr<Integrator>(const ParamSet& params)> create;
  std::string stages;
};
const std::vector<IntegratorInfo>& integrator_table();

}  // namespace ml
