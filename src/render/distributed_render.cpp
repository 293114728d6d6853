#include "render/distributed_render.h"

#include <algorithm>
#include <cstring>
#include <optional>

#include "core/error.h"
#include "render/checkpoint.h"
#include "render/interrupt.h"
#include "render/progress.h"
#include "render/stats_message.h"

namespace ml {

namespace {

constexpr int kTagPlan = 1, kTagDelta = 2, kTagStats = 3;

// What one rank renders in a round: pass `slot` over `band`, or nothing.
struct Unit {
  PassSlot slot;
  PixelBounds band;
};

std::string encode_unit(const std::optional<Unit>& u, bool stop) {
  const int32_t v[8] = {stop ? 0 : (u ? 1 : 2), u ? u->slot.pass : 0, u ? u->slot.first_sample : 0,
                        u ? u->slot.spp : 0, u ? u->band.x0 : 0, u ? u->band.x1 : 0, u ? u->band.y0 : 0,
                        u ? u->band.y1 : 0};
  return std::string(reinterpret_cast<const char*>(v), sizeof v);
}

// Returns false for "stop".
bool decode_unit(const std::string& m, std::optional<Unit>& u) {
  int32_t v[8];
  if (m.size() != sizeof v) fail("plan message of {} bytes (expected {})", m.size(), sizeof v);
  std::memcpy(v, m.data(), sizeof v);
  if (v[0] == 0) return false;
  u.reset();
  if (v[0] == 1) u = Unit{PassSlot{v[1], v[2], v[3]}, PixelBounds{v[4], v[5], v[6], v[7]}};
  return true;
}

}  // namespace

PixelBounds band_of(const PixelBounds& b, int g, int bands) {
  const int64_t h = b.height();
  return PixelBounds{b.x0, b.x1, b.y0 + int(h * g / bands), b.y0 + int(h * (g + 1) / bands)};
}

JobResult render_job(const Scene& scene, Integrator& integrator, const RenderOptions& opt, const JobSplit& split,
                     RenderStats& stats, Comm& comm, const Image* reference) {
  if (!scene.built()) fail("render: the scene was not built");
  const int w = scene.film.width, h = scene.film.height;
  const PixelBounds bounds = split.bounds.or_whole(w, h);
  const int ranks = comm.size();
  const bool root = comm.rank() == 0;
  JobResult result;
  result.root = root;

  if (!root) {  // Render what rank 0 says until it says stop; then send the statistics.
    RenderStats mine;  // this job's counters and seconds only
    for (std::optional<Unit> unit; decode_unit(comm.receive(0, kTagPlan), unit);) {
      if (!unit) continue;
      RenderOptions o = opt;
      o.progress = false;
      comm.send(0, kTagDelta, render_pass_delta(scene, integrator, o, unit->slot, unit->band, mine, {}).serialize());
    }
    comm.send(0, kTagStats, serialize_stats(mine));
    return result;
  }

  Film film(w, h);
  Timer timer;
  double spent_before = 0;
  const bool timed = opt.time_limit > 0;
  int pass = split.pass_begin, done_spp = 0;
  if (opt.resume) {
    const Checkpoint& c = *opt.resume;
    if (c.width != w || c.height != h)
      fail("the checkpoint is {}x{} but the film is {}x{}", c.width, c.height, w, h);
    film.restore(c.pixels);
    pass = c.passes;
    done_spp = c.spp;
    spent_before = c.seconds;
  } else if (pass > 0) {  // a part that starts later: the samples before it (pass_plan.h)
    for (int k = 0; k < pass; ++k) done_spp += next_pass(integrator, opt, k, done_spp).spp;
  }
  const int first_pass = pass, first_spp = done_spp;
  int target_spp = opt.spp;  // what the bar measures against
  if (split.pass_end >= 0) {
    target_spp = done_spp;
    for (int k = pass; k < split.pass_end; ++k) target_spp += next_pass(integrator, opt, k, target_spp).spp;
  }
  const auto elapsed = [&] { return spent_before + timer.seconds(); };
  const auto checkpoint = [&] {
    write_checkpoint(opt.checkpoint, Checkpoint{opt.fingerprint, pass, done_spp, elapsed(), w, h, film.pixels()});
  };
  ProgressBar bar(integrator.name(), opt.progress);
  const bool can_band = integrator.pixels_independent();
  double last_round_seconds = 0, receive_seconds = 0, add_seconds = 0, bytes_received = 0;
  int remote_passes = 0;
  Timer since_checkpoint;
  try {
    for (int round = 0;; ++round) {
      // The round's passes: one per rank (the same passes a single process makes, pass_plan.h).
      std::vector<PassSlot> slots;
      if (stop_requested()) throw JobStopped(fmt::format("rank 0 of {} was stopped (signal {})", ranks, stop_signal()), stop_signal());
      const double t = elapsed();
      const bool out_of_time = timed && ((round > 0 && t + last_round_seconds > opt.time_limit) ||
                                         (round == 0 && pass > 0 && t >= opt.time_limit));
      for (PassSlot s = next_pass(integrator, opt, pass, done_spp);
           !out_of_time && int(slots.size()) < ranks && s.spp > 0 && (split.pass_end < 0 || s.pass < split.pass_end);
           s = next_pass(integrator, opt, s.pass + 1, s.first_sample + s.spp))
        slots.push_back(s);
      if (slots.empty()) {
        for (int r = 1; r < ranks; ++r) comm.send(r, kTagPlan, encode_unit(std::nullopt, true));
        break;
      }
      // Fewer passes than ranks: split each into row bands (rank r: pass r / bands, band r % bands).
      const int bands = can_band ? std::clamp(ranks / int(slots.size()), 1, bounds.height()) : 1;
      const auto unit_of = [&](int r) -> std::optional<Unit> {
        if (r / bands >= int(slots.size())) return std::nullopt;
        return Unit{slots[size_t(r / bands)], band_of(bounds, r % bands, bands)};
      };
      for (int r = 1; r < ranks; ++r) comm.send(r, kTagPlan, encode_unit(unit_of(r), false));
      Timer round_timer;
      int round_spp = 0;
      for (const PassSlot& s : slots) round_spp += s.spp;
      const double span = std::max(1, target_spp - first_spp);
      const double before = double(done_spp - first_spp) / span;
      const Unit mine = *unit_of(0);
      std::vector<PassDelta> deltas;  // in rank order = (pass, band) order
      deltas.push_back(render_pass_delta(scene, integrator, opt, mine.slot, mine.band, stats, [&](double f) {
        bar.update(timed ? std::min(1.0, elapsed() / opt.time_limit) : before + f * round_spp / span / ranks);
      }));
      Timer t_receive;
      for (int r = 1; r < ranks; ++r) {
        const std::optional<Unit> u = unit_of(r);
        if (!u) continue;
        const std::string m = comm.receive(r, kTagDelta);
        bytes_received += double(m.size());
        deltas.push_back(PassDelta::deserialize(m));
        if (deltas.back().pass != u->slot.pass || !(deltas.back().bounds == u->band))
          fail("rank {} sent pass {} for pass {}", r, deltas.back().pass, u->slot.pass);
        if (u->band.is_whole(w, h)) ++remote_passes;
      }
      receive_seconds += t_receive.seconds();
      Timer t_add;
      size_t next = 0;
      for (const PassSlot& s : slots) {
        PassDelta layer;
        for (int g = 0; g < bands; ++g, ++next) {
          deltas[next].add_to(film);
          if (split.keep_layers) append_rows(layer, deltas[next]);
        }
        if (split.keep_layers) result.layers.push_back(std::move(layer));
        ++pass;
        done_spp += s.spp;
        const double err = reference ? compare_images(film.image(), *reference).rel_mse : -1;
        result.out.passes.push_back(PassLog{s.pass, done_spp, elapsed(), err});
      }
      add_seconds += t_add.seconds();
      last_round_seconds = round_timer.seconds();
      if (!opt.checkpoint.empty() && since_checkpoint.seconds() >= opt.checkpoint_every) {
        checkpoint();
        since_checkpoint.reset();
      }
    }
  } catch (const JobStopped& e) {
    bar.done();
    std::string what = fmt::format(
        "{}: the job stopped after {} of its passes ({} spp); a rank was killed or the job was cancelled", e.what(),
        pass, done_spp);
    if (!opt.checkpoint.empty()) {
      checkpoint();
      what += fmt::format(". Checkpoint '{}' holds them: run the same command with --resume {} (any number of ranks) "
                          "to finish the job",
                          opt.checkpoint, opt.checkpoint);
    } else {
      what += " (no --checkpoint was given: the work is lost)";
    }
    throw JobStopped(what, e.signal());
  }
  if (!opt.checkpoint.empty()) checkpoint();
  bar.done();
  for (int r = 1; r < ranks; ++r) add_stats_message(stats, comm.receive(r, kTagStats));
  stats.add_seconds("render", timer.seconds());
  if (opt.resume) stats.values["resumed_from_pass"] = double(opt.resume->passes);
  stats.values["mpi_ranks"] = double(ranks);
  if (ranks > 1) {
    stats.values["mpi_bytes_received"] = bytes_received;
    stats.values["mpi_bytes_per_pass"] = pass > first_pass ? bytes_received / (pass - first_pass) : 0.0;
    stats.values["mpi_bytes_per_remote_pass"] = remote_passes > 0 ? bytes_received / remote_passes : 0.0;
    stats.values["mpi_receive_seconds"] = receive_seconds;  // waiting for the other ranks included
    stats.values["mpi_add_seconds"] = add_seconds;
  }
  stats.passes = pass;
  stats.spp = done_spp;
  result.pass_begin = first_pass;
  result.pass_end = pass;
  result.out.image = film.image();
  result.sums = film.pixels();
  return result;
}

}  // namespace ml
