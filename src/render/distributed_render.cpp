#include "render/distributed_render.h"

#include <algorithm>
#include <cstring>

#include "core/error.h"
#include "render/checkpoint.h"
#include "render/interrupt.h"
#include "render/progress.h"
#include "render/stats_message.h"

namespace ml {

namespace {

constexpr int kTagPlan = 1, kTagDelta = 2, kTagStats = 3;

// What one rank renders in a round: consecutive passes over `band`; none: nothing.
struct Unit {
  std::vector<PassSlot> slots;
  PixelBounds band;
  int spp() const {
    int n = 0;
    for (const PassSlot& p : slots) n += p.spp;
    return n;
  }
};

// "stop" is a message of one int 0; a unit is {1, x0, x1, y0, y1, then pass, first_sample, spp
// per pass} (no passes: idle this round).
std::string encode_unit(const Unit* u) {
  std::vector<int32_t> v{u ? 1 : 0};
  if (u) {
    v.insert(v.end(), {u->band.x0, u->band.x1, u->band.y0, u->band.y1});
    for (const PassSlot& p : u->slots) v.insert(v.end(), {p.pass, p.first_sample, p.spp});
  }
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(int32_t));
}

// Returns false for "stop".
bool decode_unit(const std::string& m, Unit& u) {
  if (m.size() % 4 != 0 || m.empty()) fail("plan message of {} bytes", m.size());
  std::vector<int32_t> v(m.size() / 4);
  std::memcpy(v.data(), m.data(), m.size());
  if (v[0] == 0) return false;
  if (v.size() < 5 || (v.size() - 5) % 3 != 0) fail("plan message of {} bytes", m.size());
  u.band = PixelBounds{v[1], v[2], v[3], v[4]};
  u.slots.clear();
  for (size_t i = 5; i < v.size(); i += 3) u.slots.push_back(PassSlot{v[i], v[i + 1], v[i + 2]});
  return true;
}

// The units of one round from the passes ahead (in order). Enough passes: each rank takes
// consecutive passes up to the largest pass's samples, so that small passes (the path
// tracer's first ones: 1, 2, 4, 8 spp) share a rank and the ranks finish together. Fewer
// passes than ranks: each pass in row bands (when pixels are independent). Returns one unit
// per rank (some idle) and how many passes of `ahead` the round takes.
std::vector<Unit> plan_round(const std::vector<PassSlot>& ahead, int ranks, const PixelBounds& bounds, bool can_band,
                             size_t& taken) {
  std::vector<Unit> units(static_cast<size_t>(ranks));
  for (Unit& u : units) u.band = bounds;
  if (int(ahead.size()) < ranks) {
    const int bands = can_band ? std::clamp(ranks / int(ahead.size()), 1, bounds.height()) : 1;
    for (int r = 0; r < ranks && r / bands < int(ahead.size()); ++r)
      units[size_t(r)] = Unit{{ahead[size_t(r / bands)]}, band_of(bounds, r % bands, bands)};
    taken = ahead.size();
    return units;
  }
  int most = 0;
  for (const PassSlot& p : ahead) most = std::max(most, p.spp);
  taken = 0;
  for (Unit& u : units)
    while (taken < ahead.size() && (u.slots.empty() || u.spp() + ahead[taken].spp <= most)) u.slots.push_back(ahead[taken++]);
  return units;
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
    RenderOptions o = opt;
    o.progress = false;
    for (Unit unit; decode_unit(comm.receive(0, kTagPlan), unit);)
      for (const PassSlot& slot : unit.slots)
        comm.send(0, kTagDelta, render_pass_delta(scene, integrator, o, slot, unit.band, mine, {}).serialize());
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
  double remote_passes = 0;  // passes' worth of pixels other ranks sent
  Timer since_checkpoint;
  try {
    for (int round = 0;; ++round) {
      if (stop_requested())
        throw JobStopped(fmt::format("rank 0 of {} was stopped (signal {})", ranks, stop_signal()), stop_signal());
      const double t = elapsed();
      const bool out_of_time = timed && ((round > 0 && t + last_round_seconds > opt.time_limit) ||
                                         (round == 0 && pass > 0 && t >= opt.time_limit));
      // The passes ahead (the same passes a single process makes, pass_plan.h).
      std::vector<PassSlot> ahead;
      for (PassSlot s = next_pass(integrator, opt, pass, done_spp);
           !out_of_time && int(ahead.size()) < 4 * ranks && s.spp > 0 && (split.pass_end < 0 || s.pass < split.pass_end);
           s = next_pass(integrator, opt, s.pass + 1, s.first_sample + s.spp))
        ahead.push_back(s);
      if (ahead.empty()) {
        for (int r = 1; r < ranks; ++r) comm.send(r, kTagPlan, encode_unit(nullptr));
        break;
      }
      size_t taken = 0;
      const std::vector<Unit> units = plan_round(ahead, ranks, bounds, can_band, taken);
      for (int r = 1; r < ranks; ++r) comm.send(r, kTagPlan, encode_unit(&units[size_t(r)]));
      Timer round_timer;
      int round_spp = 0;
      for (size_t k = 0; k < taken; ++k) round_spp += ahead[k].spp;
      const double span = std::max(1, target_spp - first_spp);
      const double before = double(done_spp - first_spp) / span;
      // Rank order is pass order (then band order within a pass): the order the film adds them.
      std::vector<PassDelta> deltas;
      const Unit& mine = units[0];
      int mine_done = 0;
      for (const PassSlot& slot : mine.slots) {
        deltas.push_back(render_pass_delta(scene, integrator, opt, slot, mine.band, stats, [&](double f) {
          const double unit_f = (mine_done + f * slot.spp) / std::max(1, mine.spp());
          bar.update(timed ? std::min(1.0, elapsed() / opt.time_limit) : before + unit_f * round_spp / span);
        }));
        mine_done += slot.spp;
      }
      Timer t_receive;
      for (int r = 1; r < ranks; ++r)
        for (const PassSlot& slot : units[size_t(r)].slots) {
          const std::string m = comm.receive(r, kTagDelta);
          bytes_received += double(m.size());
          deltas.push_back(PassDelta::deserialize(m));
          if (deltas.back().pass != slot.pass || !(deltas.back().bounds == units[size_t(r)].band))
            fail("rank {} sent pass {} for pass {}", r, deltas.back().pass, slot.pass);
          remote_passes += double(units[size_t(r)].band.area()) / double(bounds.area());
        }
      receive_seconds += t_receive.seconds();
      Timer t_add;
      for (size_t next = 0; next < deltas.size();) {
        const int p = deltas[next].pass;
        PassDelta layer;
        for (; next < deltas.size() && deltas[next].pass == p; ++next) {
          deltas[next].add_to(film);
          if (split.keep_layers) append_rows(layer, deltas[next]);
        }
        if (split.keep_layers) result.layers.push_back(std::move(layer));
        const PassSlot& s = ahead[size_t(p - pass)];
        done_spp += s.spp;
        const double err = reference ? compare_images(film.image(), *reference).rel_mse : -1;
        result.out.passes.push_back(PassLog{s.pass, done_spp, elapsed(), err});
      }
      pass += int(taken);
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
