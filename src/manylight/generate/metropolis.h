// Metropolis instant radiosity (Segovia et al. 2007; §4.2.2 of the report): VPLs from
// Metropolis–Hastings chains over light paths, so that they gather where the camera looks.
//
// State: a light path as its primary-sample-space numbers (Kelemen et al. 2002,
// primary_samples.h), traced by the random walk (random_walk.h), and one of its VPLs j: the
// second vertex from the camera, the first being a pilot camera receiver (pilot.h) to which
// it connects (visibility included; the receivers are summed over).
// Target: f(u, j) = C_j(u) + ε k Φ_j(u), with C_j the image contribution of VPL j at the
// receivers and Φ_j its flux (luminance). The floor ε k Φ_j keeps f > 0 wherever a VPL carries
// light, also where the pilot sees none of it (pixels between receivers, occluded ones), so
// the estimator stays unbiased; k = ΣC/ΣΦ over an independent scale walk makes ε a fraction
// of the average contribution per unit flux.
// Mutations change the path; the VPL of the proposal is drawn ∝ f(y, ·), which makes the
// acceptance min(1, F(y)/F(x)) with F = Σ_j f_j (each path proposal below is symmetric):
//   large       fresh numbers: an independent random-walk path (reaches every f > 0 region);
//   light       every number perturbed (Kelemen's small step): the whole light subpath moves;
//   connection  only the last kConnectionNumbers numbers perturbed (the last bounces: the
//               vertices nearest the camera connection move, the rest of the path stays);
//               only a proposal that consumes as many numbers is accepted (its reverse move).
// Normalisation: b = E[F] under the random walk, from an independent bootstrap of walk paths;
// each chain starts at a bootstrap path drawn ∝ F (Veach 1997, §11.3: with b̂ from the same
// paths the estimate is unbiased for a chain of any length, no burn-in). Each of the M states
// the chains visit after their steps leaves one VPL drawn ∝ f_j, of flux Φ_j b̂ / (f_j M): all
// VPLs have the same image flux b̂ / M (Segovia et al.), and a VPL drawn m times (a rejected
// proposal repeats the state) is one record of m times that flux. M is fixed before the
// bootstrap from the records per step of a short trial chain on the scale walk, so that a
// pass holds about `vpls` records.
//
// Parameters (MetropolisOptions): vpls, chains, bootstrap, pilot, large_step, connection,
// floor (ε), rr_depth.
#pragma once
#include <array>
#include <memory>
#include <vector>

#include "core/params.h"
#include "manylight/generate/generator.h"
#include "manylight/stages.h"

namespace ml {

struct MetropolisOptions {
  size_t target_vpls = 1000;  // about this many VPL records per pass
  int chains = 8;
  int bootstrap_paths = 1024;
  int pilot_receivers = 256;
  float large_step = 0.25f;  // probability of a large step
  float connection = 0.5f;   // share of the small steps that are connection mutations (the rest: light subpath)
  float floor = 0.05f;       // ε
  int rr_depth = 1;
};

// The numbers at a path's end that a connection mutation perturbs: about two bounces.
constexpr size_t kConnectionNumbers = 8;
// Steps of the trial chain that measures how often a chain moves (it fixes M).
constexpr size_t kTrialSteps = 64;

enum MetropolisMutation { kLargeStep = 0, kLightMutation = 1, kConnectionMutation = 2 };

struct MetropolisStats {
  std::array<uint64_t, 3> proposed{}, accepted{};  // by MetropolisMutation
  uint64_t chains = 0, bootstrap_paths = 0, scale_paths = 0, states = 0, records = 0;
  double normalisation = 0, pilot_seconds = 0;  // b̂; receivers, scale walk and bootstrap
};

VPLSet generate_metropolis_vpls(const Scene& scene, const MetropolisOptions& opt, const GenerateContext& ctx,
                                uint64_t& rays, MetropolisStats& stats);

class MetropolisGenerator final : public VPLGenerator {
 public:
  explicit MetropolisGenerator(const MetropolisOptions& o) : o_(o) {}
  VPLSet generate(const Scene& scene, const GenerateContext& ctx, uint64_t& rays) const override;
  std::string to_string() const override;
  size_t expected_vpls() const override { return o_.target_vpls + o_.target_vpls / 4; }
  void add_stats(RenderStats& stats) const override;

 private:
  MetropolisOptions o_;
  mutable MetropolisStats last_;  // of the last generate(), for add_stats
};
std::unique_ptr<VPLGenerator> create_metropolis_generator(const ParamSet& params);
std::vector<StageParam> metropolis_params();

}  // namespace ml
