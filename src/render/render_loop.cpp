#include "render/render_loop.h"

#include <algorithm>

#include "core/error.h"
#include "render/interrupt.h"
#include "render/progress.h"

namespace ml {

RenderOutput render_scene(const Scene& scene, Integrator& integrator, const RenderOptions& opt, RenderStats& stats,
                          const Image* reference) {
  if (!scene.built()) fail("render: the scene was not built");
  if (reference && (reference->width != scene.film.width || reference->height != scene.film.height))
    fail("reference image is {}x{} but the film is {}x{}", reference->width, reference->height, scene.film.width,
         scene.film.height);
  Film film(scene.film.width, scene.film.height);
  RenderOutput out;
  ProgressBar bar(integrator.name(), opt.progress);
  Timer timer;
  const bool timed = opt.time_limit > 0;
  int done_spp = 0, pass = 0;
  double last_pass_seconds = 0;
  for (;; ++pass) {
    // A stop request (SIGINT / SIGTERM) ends the render after a whole pass: at least one.
    if (pass > 0 && stop_requested()) {
      out.interrupted = true;
      break;
    }
    if (timed) {
      // Stop when the next pass (about as long as the last) would overrun the budget.
      double t = timer.seconds();
      if (pass > 0 && t + last_pass_seconds > opt.time_limit) break;
    } else if (done_spp >= opt.spp) {
      break;
    }
    int left = timed ? (1 << 20) : opt.spp - done_spp;
    int spp = std::max(1, std::min(integrator.pass_spp(pass, left), left));
    Timer pass_timer;
    const double before = timed ? std::min(1.0, timer.seconds() / opt.time_limit) : double(done_spp) / opt.spp;
    const double share = timed ? 0.0 : double(spp) / opt.spp;
    integrator.render_pass(scene, opt, pass, done_spp, spp, film, stats,
                           [&](double f) { bar.update(timed ? std::min(1.0, timer.seconds() / opt.time_limit) : before + share * f); });
    last_pass_seconds = pass_timer.seconds();
    done_spp += spp;
    double err = -1;
    if (reference) err = compare_images(film.image(), *reference).rel_mse;
    out.passes.push_back(PassLog{pass, done_spp, timer.seconds(), err});
  }
  bar.done();
  stats.add_seconds("render", timer.seconds());
  stats.passes = pass;
  stats.spp = done_spp;
  out.image = film.image();
  return out;
}

}  // namespace ml
