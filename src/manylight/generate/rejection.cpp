#include "manylight/generate/rejection.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include <fmt/format.h>

#include "core/error.h"
#include "core/parallel.h"
#include "core/sampler.h"
#include "manylight/generate/pilot.h"
#include "manylight/generate/random_walk.h"

namespace ml {

namespace {

// Φ_i of each VPL of `vpls` (parallel); `rays` gets the shadow rays.
std::vector<float> contributions(const Scene& scene, std::span<const PilotReceiver> receivers,
                                 const std::vector<VPL>& vpls, float g_bound, uint64_t& rays) {
  std::vector<float> phi(vpls.size());
  std::atomic<uint64_t> shadow{0};
  parallel_for(vpls.size(), 64, [&](size_t b, size_t e) {
    uint64_t local = 0;
    for (size_t i = b; i < e; ++i) phi[i] = pilot_contribution(scene, receivers, vpls[i], local, g_bound);
    shadow.fetch_add(local, std::memory_order_relaxed);
  });
  rays += shadow.load();
  return phi;
}

}  // namespace

VPLSet generate_rejection_vpls(const Scene& scene, const RejectionOptions& opt, const GenerateContext& ctx,
                               uint64_t& rays, RejectionStats& stats) {
  stats = RejectionStats{};
  VPLSet set;
  if (scene.lights.empty()) return set;
  RandomWalkOptions walk = walk_for_pass(ctx, opt.rr_depth);
  const uint64_t seed = pass_seed(ctx);

  // The pilot: receivers, and Φ_v from VPLs of an independent walk (per light path, as the
  // candidates' fluxes are before Eq. 6 divides them).
  Timer t_pilot;
  const std::vector<PilotReceiver> receivers =
      trace_pilot_receivers(scene, opt.pilot_receivers, hash_combine(seed, 0x91ULL), ctx.max_depth, rays);
  walk.seed = hash_combine(seed, 0x92ULL);
  LightPathBatch pilot;
  for (uint64_t first = 0; pilot.vpls.size() < size_t(opt.pilot_vpls) && first < (uint64_t(1) << 20);) {
    const size_t n = std::min(256, opt.pilot_vpls);
    LightPathBatch b = trace_light_paths(scene, walk, first, n);
    first += n;
    pilot.vpls.insert(pilot.vpls.end(), b.vpls.begin(), b.vpls.end());
    rays += b.rays;
  }
  if (pilot.vpls.size() > size_t(opt.pilot_vpls)) pilot.vpls.resize(size_t(opt.pilot_vpls));  // an average: any cut
  const float dmin = opt.pilot_clamping * scene.bounding_radius();
  const float g_bound = opt.pilot_clamping > 0.f ? 1.f / (dmin * dmin) : kInfinity;
  const std::vector<float> pilot_phi = contributions(scene, receivers, pilot.vpls, g_bound, rays);
  double phi_v = 0;
  for (float f : pilot_phi) phi_v += f;
  phi_v = pilot.vpls.empty() ? 0 : phi_v / double(pilot.vpls.size());
  stats.pilot_seconds = t_pilot.seconds();
  stats.average_contribution = phi_v;

  // Candidates, path by path, until the target is kept. With no VPL seen by the pilot (Φ_v = 0)
  // every candidate is kept: the random walk.
  walk.seed = seed;
  uint64_t first = 0;
  size_t batch = std::clamp<size_t>(opt.target_vpls / 4, 256, size_t(1) << 16);
  while (set.vpls.size() < opt.target_vpls) {
    LightPathBatch b = trace_light_paths(scene, walk, first, batch);
    rays += b.rays;
    const std::vector<float> phi = contributions(scene, receivers, b.vpls, g_bound, rays);
    for (size_t path = 0, begin = 0; path < b.path_end.size() && set.vpls.size() < opt.target_vpls; ++path) {
      Sampler accept(hash_combine(seed, 0xacceULL), first + path);  // its own stream: thread-count free
      for (size_t i = begin; i < b.path_end[path]; ++i) {
        ++stats.candidates;
        const float p = phi_v > 0 ? std::min(float(double(phi[i]) / phi_v) + opt.epsilon, 1.f) : 1.f;
        if (accept.next_1d() >= p) continue;
        VPL v = b.vpls[i];
        v.flux = v.flux / p;  // Eq. 7: the kept VPL stands for the rejected ones like it
        set.vpls.push_back(v);
        ++stats.accepted;
      }
      begin = b.path_end[path];
      ++stats.light_paths;
    }
    first += batch;
    if (first > (uint64_t(1) << 34)) fail("VPL generation: lights emit no usable paths");
    if (set.vpls.empty() && first > 1000000) break;  // nothing is ever hit
    // The next batch from the acceptance so far, within a factor of 4 of this one.
    const double rate = stats.candidates > 0 ? double(stats.accepted) / double(first) : 0.0;
    const size_t want = rate > 0 ? size_t(double(opt.target_vpls - std::min(opt.target_vpls, set.vpls.size())) / rate) + 64 : batch * 4;
    batch = std::min<size_t>(std::clamp<size_t>(want, batch / 4 + 1, batch * 4), size_t(1) << 16);  // memory: a batch at a time
  }
  // Eq. 6: every flux over the number of light paths traced (kept or not).
  for (VPL& v : set.vpls) v.flux = v.flux / float(stats.light_paths);
  append_delta_light_vpls(scene, walk, set);
  set.light_paths = stats.light_paths;
  return set;
}

VPLSet RejectionGenerator::generate(const Scene& scene, const GenerateContext& ctx, uint64_t& rays) const {
  return generate_rejection_vpls(scene, o_, ctx, rays, last_);
}

void RejectionGenerator::add_stats(RenderStats& stats) const {
  auto& v = stats.values;
  v["rejection_candidates"] += double(last_.candidates);
  v["rejection_accepted"] += double(last_.accepted);
  v["rejection_acceptance_rate"] = v["rejection_candidates"] > 0 ? v["rejection_accepted"] / v["rejection_candidates"] : 0;
  v["rejection_pilot_seconds"] += last_.pilot_seconds;
  v["rejection_average_contribution"] = last_.average_contribution;
  stats.add_seconds("vpl_pilot", last_.pilot_seconds);
}

std::string RejectionGenerator::to_string() const {
  return fmt::format(
      "rejection of unimportant VPLs ({} per pass; {} pilot receivers, {} pilot VPLs, epsilon {}, pilot clamping {})",
      o_.target_vpls, o_.pilot_receivers, o_.pilot_vpls, o_.epsilon, o_.pilot_clamping);
}

std::vector<StageParam> rejection_params() {
  const RejectionOptions d;
  return {{"vpls", std::to_string(d.target_vpls), "VPLs kept per pass"},
          {"pilot", std::to_string(d.pilot_receivers), "camera receivers that estimate each candidate's contribution"},
          {"pilot_vpls", std::to_string(d.pilot_vpls), "random-walk VPLs that estimate the average contribution"},
          {"epsilon", fmt::format("{}", d.epsilon), "added to every acceptance probability (keeps it above 0)"},
          {"pilot_clamping", fmt::format("{}", d.pilot_clamping),
           "G in the contribution estimate bounded at 1/(this x scene radius)^2 (0: unbounded)"},
          {"rr_depth", std::to_string(d.rr_depth), "light-path vertex from which Russian roulette applies"}};
}

std::unique_ptr<VPLGenerator> create_rejection_generator(const ParamSet& p) {
  RejectionOptions o;
  const int vpls = p.get_int("vpls", int(o.target_vpls));
  if (vpls <= 0 || vpls > (1 << 26)) fail("{}: parameter 'vpls' must be in [1, 2^26], not {}", p.origin("vpls"), vpls);
  o.target_vpls = size_t(vpls);
  o.pilot_receivers = get_count_param(p, "pilot", o.pilot_receivers, 1);
  o.pilot_vpls = get_count_param(p, "pilot_vpls", o.pilot_vpls, 1);
  if (o.pilot_receivers > (1 << 20) || o.pilot_vpls > (1 << 20))
    fail("{}: parameters 'pilot' and 'pilot_vpls' must be at most 2^20 (each candidate costs a shadow ray per pilot receiver)",
         p.origin(o.pilot_receivers > (1 << 20) ? "pilot" : "pilot_vpls"));
  o.epsilon = p.get_float("epsilon", o.epsilon);
  if (!(o.epsilon > 0.f && o.epsilon <= 1.f))
    fail("{}: parameter 'epsilon' must be in (0, 1] (0 would make the estimator biased), not {}", p.origin("epsilon"),
         o.epsilon);
  o.pilot_clamping = p.get_float("pilot_clamping", o.pilot_clamping);
  if (!(o.pilot_clamping >= 0.f && o.pilot_clamping <= 1.f))
    fail("{}: parameter 'pilot_clamping' must be in [0, 1], not {}", p.origin("pilot_clamping"), o.pilot_clamping);
  o.rr_depth = p.get_int("rr_depth", o.rr_depth);
  if (o.rr_depth < 0) fail("{}: parameter 'rr_depth' = {} must be at least 0", p.origin("rr_depth"), o.rr_depth);
  return std::make_unique<RejectionGenerator>(o);
}

}  // namespace ml
