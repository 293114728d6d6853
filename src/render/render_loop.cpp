#include "render/render_loop.h"

#include <algorithm>

#include "core/error.h"
#include "render/checkpoint.h"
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
  double spent_before = 0;  // render seconds of the run a checkpoint came from
  if (opt.resume) {
    const Checkpoint& c = *opt.resume;
    if (c.width != film.width() || c.height != film.height())
      fail("the checkpoint is {}x{} but the film is {}x{}", c.width, c.height, film.width(), film.height());
    film.restore(c.pixels);
    pass = c.passes;
    done_spp = c.spp;
    spent_before = c.seconds;
  }
  const auto elapsed = [&] { return spent_before + timer.seconds(); };
  const auto checkpoint = [&] {
    write_checkpoint(opt.checkpoint,
                     Checkpoint{opt.fingerprint, pass, done_spp, elapsed(), film.width(), film.height(), film.pixels()});
  };
  Timer since_checkpoint;
  double last_pass_seconds = 0;
  const int first_pass = pass;
  for (;; ++pass) {
    // A stop request (SIGINT / SIGTERM) ends the render after a whole pass: at least one.
    if (pass > first_pass && (stop_requested() || (opt.stop && opt.stop->load()))) {
      out.interrupted = true;
      break;
    }
    if (timed) {
      // Stop when the next pass (about as long as the last) would overrun the budget.
      double t = elapsed();
      if (pass > first_pass && t + last_pass_seconds > opt.time_limit) break;
      if (pass == first_pass && pass > 0 && t >= opt.time_limit) break;  // resumed with no time left
    } else if (done_spp >= opt.spp) {
      break;
    }
    int left = timed ? (1 << 20) : opt.spp - done_spp;
    int spp = std::max(1, std::min(integrator.pass_spp(pass, left), left));
    Timer pass_timer;
    const double before = timed ? std::min(1.0, elapsed() / opt.time_limit) : double(done_spp) / opt.spp;
    const double share = timed ? 0.0 : double(spp) / opt.spp;
    integrator.render_pass(scene, opt, pass, done_spp, spp, film, stats,
                           [&](double f) {
                             const double done = timed ? std::min(1.0, elapsed() / opt.time_limit) : before + share * f;
                             bar.update(done);
                             if (opt.on_progress) opt.on_progress(done);
                           });
    last_pass_seconds = pass_timer.seconds();
    done_spp += spp;
    double err = -1;
    if (reference) err = compare_images(film.image(), *reference).rel_mse;
    out.passes.push_back(PassLog{pass, done_spp, elapsed(), err});
    if (!opt.checkpoint.empty() && (since_checkpoint.seconds() >= opt.checkpoint_every || stop_requested())) {
      ++pass;  // the state after this pass
      checkpoint();
      --pass;
      since_checkpoint.reset();
    }
  }
  if (!opt.checkpoint.empty()) checkpoint();  // the final state: resuming it renders nothing more
  bar.done();
  stats.add_seconds("render", timer.seconds());
  if (opt.resume) stats.values["resumed_from_pass"] = double(opt.resume->passes);
  stats.passes = pass;
  stats.spp = done_spp;
  out.image = film.image();
  return out;
}

}  // namespace ml
