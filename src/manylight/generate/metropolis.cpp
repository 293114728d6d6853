#include "manylight/generate/metropolis.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include <fmt/format.h>

#include "core/error.h"
#include "core/parallel.h"
#include "core/sampler.h"
#include "manylight/generate/pilot.h"
#include "manylight/generate/primary_samples.h"
#include "manylight/generate/random_walk.h"

namespace ml {

namespace {

// A light path: its numbers, its VPLs (fluxes per path) and the terms of its target.
struct PathState {
  std::vector<float> u;
  std::vector<VPL> vpls;
  std::vector<float> contribution;  // C_j of each VPL at the pilot receivers
  double f = 0;                     // F = Σ_j f_j
  std::vector<double> cdf;          // Σ_{i<=j} f_i: the VPL a visit picks
  double f_of(size_t j) const { return cdf[j] - (j > 0 ? cdf[j - 1] : 0.0); }
  double flux_sum() const {
    double phi = 0;
    for (const VPL& v : vpls) phi += v.flux.luminance();
    return phi;
  }
  double contribution_sum() const {
    double c = 0;
    for (float x : contribution) c += x;
    return c;
  }
};

struct PathEvaluator {
  const Scene& scene;
  const RandomWalkOptions& walk;
  std::span<const PilotReceiver> receivers;
  double floor_k = 0;  // ε k

  // The path the numbers `u` (extended from `fresh`) make, with its target.
  PathState trace(std::vector<float> u, Sampler& fresh, uint64_t& rays) const {
    PathState s;
    PrimarySamples numbers(std::move(u), fresh);
    trace_light_path(scene, walk, numbers, s.vpls, rays);
    s.u = std::move(numbers).consumed();
    for (const VPL& v : s.vpls) s.contribution.push_back(pilot_contribution(scene, receivers, v, rays));
    set_target(s);
    return s;
  }
  // f_j = C_j + ε k Φ_j and their sum.
  void set_target(PathState& s) const {
    s.cdf.resize(s.vpls.size());
    double acc = 0;
    for (size_t j = 0; j < s.vpls.size(); ++j)
      s.cdf[j] = acc += double(s.contribution[j]) + floor_k * double(s.vpls[j].flux.luminance());
    s.f = acc;
  }
};

// The VPL a visit of `s` leaves, drawn ∝ f_j.
size_t pick_vpl(const PathState& s, float u) {
  const auto it = std::upper_bound(s.cdf.begin(), s.cdf.end(), double(u) * s.f);
  return std::min(size_t(it - s.cdf.begin()), s.cdf.size() - 1);
}

// `count` independent walk paths from stream `seed` (parallel, thread-count free).
std::vector<PathState> trace_paths(const PathEvaluator& ev, uint64_t seed, size_t count, uint64_t& rays) {
  std::vector<PathState> paths(count);
  std::atomic<uint64_t> total{0};
  parallel_for(count, 16, [&](size_t b, size_t e) {
    uint64_t local = 0;
    for (size_t i = b; i < e; ++i) {
      Sampler fresh(seed, i);
      paths[i] = ev.trace({}, fresh, local);
    }
    total.fetch_add(local, std::memory_order_relaxed);
  });
  rays += total.load();
  return paths;
}

// Paths drawn ∝ f: the chains' starting states.
struct StartDistribution {
  std::vector<double> cdf;
  explicit StartDistribution(const std::vector<PathState>& paths) : cdf(paths.size()) {
    double acc = 0;
    for (size_t i = 0; i < paths.size(); ++i) cdf[i] = acc += paths[i].f;
  }
  double total() const { return cdf.empty() ? 0 : cdf.back(); }
  size_t sample(float u) const {
    const auto it = std::upper_bound(cdf.begin(), cdf.end(), double(u) * total());
    return std::min(size_t(it - cdf.begin()), cdf.size() - 1);
  }
};

// n visits' VPL picks (∝ f_j) as (VPL, times drawn), in VPL order.
std::vector<std::pair<size_t, uint64_t>> visit_picks(const PathState& s, uint64_t n, Sampler& rng) {
  std::vector<uint64_t> times(s.vpls.size(), 0);
  for (uint64_t t = 0; t < n; ++t) ++times[pick_vpl(s, rng.next_1d())];
  std::vector<std::pair<size_t, uint64_t>> out;
  for (size_t j = 0; j < times.size(); ++j)
    if (times[j] > 0) out.emplace_back(j, times[j]);
  return out;
}

struct ChainCounts {
  std::array<uint64_t, 3> proposed{}, accepted{};
  uint64_t rays = 0;
};

// `steps` Metropolis–Hastings steps from `cur` (f > 0); emit(state, n) for every state the
// chain visits, n the steps it stayed (a rejected proposal repeats the state).
template <class Emit>
void run_chain(const PathEvaluator& ev, const MetropolisOptions& opt, PathState cur, size_t steps, Sampler& rng,
               ChainCounts& counts, Emit&& emit) {
  uint64_t stay = 0;
  for (size_t step = 0; step < steps; ++step) {
    const float r = rng.next_1d();
    const int kind = r < opt.large_step                                           ? kLargeStep
                     : (r - opt.large_step) < opt.connection * (1.f - opt.large_step) ? kConnectionMutation
                                                                                   : kLightMutation;
    std::vector<float> u;  // a large step: all numbers fresh
    if (kind != kLargeStep) {
      u = cur.u;
      const size_t from =
          kind == kConnectionMutation && u.size() > kConnectionNumbers ? u.size() - kConnectionNumbers : 0;
      for (size_t i = from; i < u.size(); ++i) u[i] = kelemen_perturb(u[i], rng);
    }
    PathState y = ev.trace(std::move(u), rng, counts.rays);
    // A connection mutation is its own reverse only between paths of as many numbers.
    const bool reversible = kind != kConnectionMutation || y.u.size() == cur.u.size();
    const double a = reversible ? std::min(1.0, y.f / cur.f) : 0.0;
    ++counts.proposed[size_t(kind)];
    if (double(rng.next_1d()) < a) {
      ++counts.accepted[size_t(kind)];
      if (stay > 0) emit(cur, stay);
      cur = std::move(y);
      stay = 0;
    }
    ++stay;
  }
  if (stay > 0) emit(cur, stay);
}

}  // namespace

VPLSet generate_metropolis_vpls(const Scene& scene, const MetropolisOptions& opt, const GenerateContext& ctx,
                                uint64_t& rays, MetropolisStats& stats) {
  stats = MetropolisStats{};
  VPLSet set;
  if (scene.lights.empty()) return set;
  RandomWalkOptions walk = walk_for_pass(ctx, opt.rr_depth);
  const uint64_t seed = pass_seed(ctx);

  Timer t_pilot;
  const std::vector<PilotReceiver> receivers =
      trace_pilot_receivers(scene, opt.pilot_receivers, hash_combine(seed, 0x91ULL), ctx.max_depth, rays);
  PathEvaluator ev{scene, walk, receivers};

  // The scale walk, independent of the bootstrap and the chains, so that f and the number of
  // steps are fixed before b̂ is estimated: k = ΣC/ΣΦ for the floor; VPLs per path under f.
  std::vector<PathState> scale =
      trace_paths(ev, hash_combine(seed, 0x5ca1eULL), size_t(std::max(64, opt.bootstrap_paths / 4)), rays);
  double sum_c = 0, sum_phi = 0;
  for (const PathState& s : scale) sum_c += s.contribution_sum(), sum_phi += s.flux_sum();
  ev.floor_k = double(opt.floor) * (sum_c > 0 && sum_phi > 0 ? sum_c / sum_phi : 1.0);  // any k > 0 is unbiased
  double sum_f = 0;
  for (PathState& s : scale) {
    ev.set_target(s);
    sum_f += s.f;
  }

  // The bootstrap: b̂ = mean f under the walk, and the chains' starting states (∝ f).
  const std::vector<PathState> boot =
      trace_paths(ev, hash_combine(seed, 0xb0075ULL), size_t(opt.bootstrap_paths), rays);
  const StartDistribution starts(boot);
  const double b = starts.total() / double(boot.size());
  stats.pilot_seconds = t_pilot.seconds();
  stats.bootstrap_paths = boot.size();
  stats.scale_paths = scale.size();
  stats.normalisation = b;
  set.light_paths = boot.size();
  if (!(b > 0)) {  // no bootstrap path leaves light: the estimate is 0
    append_delta_light_vpls(scene, walk, set);
    return set;
  }

  // The steps M: a pass holds about `vpls` records (distinct VPLs of the visits), measured
  // per step by a short trial chain from the scale walk (its own stream, fixed before b̂).
  const size_t chains = size_t(opt.chains);
  double records_per_step = 1;  // no scale path left light: no trial
  if (sum_f > 0) {
    const StartDistribution trial_starts(scale);
    Sampler rng(hash_combine(seed, 0x7e1a1ULL), 0);
    ChainCounts trial;
    double records = 0;
    run_chain(ev, opt, scale[trial_starts.sample(rng.next_1d())], kTrialSteps, rng, trial,
              [&](const PathState& s, uint64_t n) { records += double(visit_picks(s, n, rng).size()); });
    rays += trial.rays;
    records_per_step = std::clamp(records / double(kTrialSteps), 0.05, 64.0);
  }
  const size_t steps = std::max<size_t>(1, size_t(std::ceil(double(opt.target_vpls) / records_per_step / double(chains))));
  const double states = double(steps * chains);  // M
  stats.chains = chains;
  stats.states = steps * chains;

  std::vector<std::vector<VPL>> out(chains);
  std::vector<ChainCounts> counts(chains);
  parallel_for(chains, 1, [&](size_t c0, size_t c1) {
    for (size_t c = c0; c < c1; ++c) {
      Sampler rng(hash_combine(seed, 0xc4a1ULL), c);  // the chain's own stream
      const PathState& start = boot[starts.sample(rng.next_1d())];
      // n visits of a state: n VPLs drawn ∝ f_j, each of flux Φ_j b̂ / (f_j M) (the same image
      // flux b̂ / M); a VPL drawn m times is one record of m times that flux.
      run_chain(ev, opt, start, steps, rng, counts[c], [&](const PathState& s, uint64_t n) {
        for (const auto& [j, m] : visit_picks(s, n, rng)) {
          VPL v = s.vpls[j];
          v.flux = v.flux * float(b * double(m) / (s.f_of(j) * states));
          out[c].push_back(v);
        }
      });
    }
  });
  for (size_t c = 0; c < chains; ++c) {  // in chain order: thread-count free
    set.vpls.insert(set.vpls.end(), out[c].begin(), out[c].end());
    rays += counts[c].rays;
    for (size_t i = 0; i < 3; ++i) stats.proposed[i] += counts[c].proposed[i], stats.accepted[i] += counts[c].accepted[i];
  }
  stats.records = set.vpls.size();
  append_delta_light_vpls(scene, walk, set);
  return set;
}

VPLSet MetropolisGenerator::generate(const Scene& scene, const GenerateContext& ctx, uint64_t& rays) const {
  return generate_metropolis_vpls(scene, o_, ctx, rays, last_);
}

void MetropolisGenerator::add_stats(RenderStats& stats) const {
  auto& v = stats.values;
  static const char* const kinds[3] = {"large_step", "light", "connection"};
  for (size_t i = 0; i < 3; ++i) {
    const std::string key = std::string("metropolis_") + kinds[i];
    v[key + "_proposed"] += double(last_.proposed[i]);
    v[key + "_accepted"] += double(last_.accepted[i]);
    v[key + "_acceptance"] = v[key + "_proposed"] > 0 ? v[key + "_accepted"] / v[key + "_proposed"] : 0;
  }
  v["metropolis_chains"] = double(last_.chains);
  v["metropolis_bootstrap_paths"] += double(last_.bootstrap_paths);
  v["metropolis_scale_paths"] += double(last_.scale_paths);
  v["metropolis_states"] += double(last_.states);
  v["metropolis_records"] += double(last_.records);
  v["metropolis_normalisation"] = last_.normalisation;
  v["metropolis_pilot_seconds"] += last_.pilot_seconds;
  stats.add_seconds("vpl_pilot", last_.pilot_seconds);
}

std::string MetropolisGenerator::to_string() const {
  return fmt::format(
      "Metropolis instant radiosity (about {} VPLs per pass; {} chains, {} bootstrap paths, {} pilot receivers, "
      "large steps {}, connection mutations {}, floor {})",
      o_.target_vpls, o_.chains, o_.bootstrap_paths, o_.pilot_receivers, o_.large_step, o_.connection, o_.floor);
}

std::vector<StageParam> metropolis_params() {
  const MetropolisOptions d;
  return {{"vpls", std::to_string(d.target_vpls), "VPL records per pass, about (repeats of a chain state are one record)"},
          {"chains", std::to_string(d.chains), "Metropolis chains (run in parallel, each seeded by the pass and its index)"},
          {"bootstrap", std::to_string(d.bootstrap_paths), "random-walk paths that estimate the normalisation and start the chains"},
          {"pilot", std::to_string(d.pilot_receivers), "camera receivers at which the target (image contribution) is estimated"},
          {"large_step", fmt::format("{}", d.large_step), "probability of a large step (fresh random numbers)"},
          {"connection", fmt::format("{}", d.connection), "share of the small steps that are connection mutations (the path's last bounces); the rest perturb the whole light subpath"},
          {"floor", fmt::format("{}", d.floor), "target floor, a fraction of the average contribution per unit flux (keeps f > 0 where light goes: unbiased)"},
          {"rr_depth", std::to_string(d.rr_depth), "light-path vertex from which Russian roulette applies"}};
}

std::unique_ptr<VPLGenerator> create_metropolis_generator(const ParamSet& p) {
  MetropolisOptions o;
  const int vpls = p.get_int("vpls", int(o.target_vpls));
  if (vpls <= 0 || vpls > (1 << 26)) fail("{}: parameter 'vpls' must be in [1, 2^26], not {}", p.origin("vpls"), vpls);
  o.target_vpls = size_t(vpls);
  o.chains = get_count_param(p, "chains", o.chains, 1);
  o.bootstrap_paths = get_count_param(p, "bootstrap", o.bootstrap_paths, 1);
  o.pilot_receivers = get_count_param(p, "pilot", o.pilot_receivers, 1);
  o.large_step = p.get_float("large_step", o.large_step);
  if (!(o.large_step > 0.f && o.large_step <= 1.f))
    fail("{}: parameter 'large_step' must be in (0, 1] (without large steps a chain may never reach parts of the "
         "path space), not {}", p.origin("large_step"), o.large_step);
  o.connection = p.get_float("connection", o.connection);
  if (!(o.connection >= 0.f && o.connection <= 1.f))
    fail("{}: parameter 'connection' must be in [0, 1], not {}", p.origin("connection"), o.connection);
  o.floor = p.get_float("floor", o.floor);
  if (!(o.floor > 0.f && o.floor <= 1.f))
    fail("{}: parameter 'floor' must be in (0, 1] (0 would make the estimator biased), not {}", p.origin("floor"),
         o.floor);
  o.rr_depth = p.get_int("rr_depth", o.rr_depth);
  if (o.rr_depth < 0) fail("{}: parameter 'rr_depth' = {} must be at least 0", p.origin("rr_depth"), o.rr_depth);
  return std::make_unique<MetropolisGenerator>(o);
}

}  // namespace ml
