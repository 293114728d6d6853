// Rejection of unimportant VPLs (Georgiev & Slusallek 2010; §4.2.1, Eq. 7 of the report):
// random-walk VPLs are candidates; each one's image contribution Φ_i is estimated at a few
// camera receivers (pilot.h, visibility included) and the candidate is kept with probability
//   p_i = min(Φ_i / Φ_v + ε, 1),  its flux divided by p_i,
// where Φ_v, the contribution of an average VPL, comes from pilot random-walk VPLs. The flux
// of every kept VPL is divided by the number of light paths traced (Eq. 6), so the set is an
// unbiased VPL estimator whatever the acceptance; only where the VPLs go changes.
//
// Parameters (RejectionOptions): vpls (kept VPLs per pass), pilot (camera receivers),
// pilot_vpls (VPLs that estimate Φ_v), epsilon, pilot_clamping (the bound of G in Φ_i),
// rr_depth (as random-walk).
#pragma once
#include <memory>
#include <vector>

#include "core/params.h"
#include "manylight/generate/generator.h"
#include "manylight/stages.h"

namespace ml {

struct RejectionOptions {
  size_t target_vpls = 1000;
  int pilot_receivers = 256;
  int pilot_vpls = 256;
  float epsilon = 0.05f;
  // Φ_i with G bounded at 1/(pilot_clamping x the scene's bounding radius)^2 (0: unbounded): a
  // VPL next to one pilot receiver would otherwise dominate Φ_v, and every typical VPL would be
  // kept with about ε and weight 1/ε. Only the acceptance changes: the estimator stays unbiased.
  float pilot_clamping = 0.1f;
  int rr_depth = 1;
};

struct RejectionStats {
  uint64_t candidates = 0, accepted = 0, light_paths = 0;
  double pilot_seconds = 0, average_contribution = 0;
};

// One pass's set; `stats` gets its figures.
VPLSet generate_rejection_vpls(const Scene& scene, const RejectionOptions& opt, const GenerateContext& ctx,
                               uint64_t& rays, RejectionStats& stats);

class RejectionGenerator final : public VPLGenerator {
 public:
  explicit RejectionGenerator(const RejectionOptions& o) : o_(o) {}
  VPLSet generate(const Scene& scene, const GenerateContext& ctx, uint64_t& rays) const override;
  std::string to_string() const override;
  size_t expected_vpls() const override { return o_.target_vpls; }
  void add_stats(RenderStats& stats) const override;

 private:
  RejectionOptions o_;
  mutable RejectionStats last_;  // of the last generate(), for add_stats
};
std::unique_ptr<VPLGenerator> create_rejection_generator(const ParamSet& params);
std::vector<StageParam> rejection_params();

}  // namespace ml
