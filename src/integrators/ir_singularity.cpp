#include "integrators/ir_singularity.h"

#include <fmt/format.h>

#include <algorithm>

#include "core/error.h"
#include "manylight/kernel/point_vpl.h"

namespace ml {

IRSingularity::IRSingularity(const ParamSet& p, bool bounded, const std::string& evaluator, bool per_receiver) {
  std::string m = p.get_string("singularity", "clamp");
  if (m == "clamp") {
    mode_ = Mode::Clamp;
  } else if (m == "vsl") {
    mode_ = Mode::Vsl;
    vsl_.radius = p.get_float("vsl_radius", vsl_.radius);
    vsl_.k = p.get_int("vsl_k", vsl_.k);
    vsl_.k_factor = p.get_float("vsl_factor", vsl_.k_factor);
    vsl_.samples = p.get_int("vsl_samples", vsl_.samples);
    vsl_.max_radius = p.get_float("vsl_max_radius", vsl_.max_radius);
    if (bounded)
      fail("{}: singularity 'vsl' replaces the G bound; remove 'clamp' / 'clamping'", p.origin("singularity"));
    VSLKernel check(vsl_);  // reports bad vsl_* values now rather than at render time
    (void)check;
  } else if (m == "compensate") {
    mode_ = Mode::Compensate;
    compensation_depth_ = p.get_int("compensation_depth", compensation_depth_);
    if (!bounded)
      fail("{}: singularity 'compensate' needs a finite G bound: set 'clamp' or 'clamping'", p.origin("singularity"));
    if (!per_receiver)
      fail("{}: singularity 'compensate' needs a per-receiver evaluator (brute, lightcuts, stochastic) without "
           "reconstruction cuts, not '{}'",
           p.origin("singularity"), evaluator);
    if (compensation_depth_ < 1 || compensation_depth_ > 64)
      fail("{}: parameter 'compensation_depth' = {} must be in [1, 64]", p.origin("compensation_depth"),
           compensation_depth_);
  } else {
    fail("{}: parameter 'singularity' must be 'clamp', 'vsl', 'compensate', 'screen-space' or 'local', not '{}'", p.origin("singularity"), m);
  }
}

std::unique_ptr<VPLKernel> IRSingularity::make_kernel(float g_bound, float clamp_contribution) const {
  if (mode_ == Mode::Vsl) return std::make_unique<VSLKernel>(vsl_);
  return std::make_unique<PointVPLKernel>(g_bound, clamp_contribution);
}

void IRSingularity::attach_radii(const VPLKernel& kernel, VPLSet& vpls) const {
  const auto* vsl = dynamic_cast<const VSLKernel*>(&kernel);
  if (!vsl || vsl->radii().size() != vpls.size()) return;
  for (size_t j = 0; j < vpls.size(); ++j) vpls.vpls[j].radius = vsl->radii()[j];
}

void IRSingularity::prepare(float g_bound, bool direct_as_vpls) {
  if (mode_ != Mode::Compensate || compensation_) return;
  CompensationOptions o;
  o.g_bound = g_bound;
  o.depth = compensation_depth_;
  o.direct_as_vpls = direct_as_vpls;
  compensation_ = std::make_unique<PathCompensation>(o);
}

RGB IRSingularity::compensate(const Scene& scene, const Receiver& r, const VPLSet& vpls, const VPLKernel& kernel,
                              const VPLEvaluator& evaluator, Sampler& sampler, LocalCounts& counts,
                              ShadeCounts& shade) const {
  if (!compensation_) return RGB(0.f);
  Timer t;
  RGB c = compensation_->estimate(scene, r, vpls, kernel, evaluator, sampler, counts, shade);
  comp_seconds_.fetch_add(t.seconds(), std::memory_order_relaxed);
  return c;
}

void IRSingularity::split_shading_seconds(double shading_wall, RenderStats& stats) const {
  if (mode_ != Mode::Compensate) {
    stats.add_seconds("shading", shading_wall);
    return;
  }
  double li = li_seconds_.exchange(0.0), comp = comp_seconds_.exchange(0.0);
  double share = li > 0 ? std::clamp(comp / li, 0.0, 1.0) : 0.0;
  stats.add_seconds("shading", shading_wall * (1.0 - share));
  stats.add_seconds("compensation", shading_wall * share);
}

std::string IRSingularity::to_string() const {
  switch (mode_) {
    case Mode::Clamp: return "singularity: bounded point kernel";
    case Mode::Vsl: return "singularity: " + VSLKernel(vsl_).to_string();
    case Mode::Compensate:
      return compensation_ ? "singularity: " + compensation_->to_string()
                           : fmt::format("singularity: path-traced bias compensation (depth {})", compensation_depth_);
  }
  return "";
}

}  // namespace ml
