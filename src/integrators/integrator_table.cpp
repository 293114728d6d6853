// The create-by-name table of methods (--method): the reference path tracer, and the
// many-light presets, each a named choice of the four stages (manylight/stages.h) and of
// where direct light comes from. Adding a preset is one row here.
#include <fmt/format.h>

#include "integrators/many_light.h"
#include "integrators/path_tracer.h"
#include "render/integrator.h"

namespace ml {

namespace {

IntegratorInfo preset(const char* description, const ManyLightPreset& p) {
  return IntegratorInfo{p.name, description,
                        [p](const ParamSet& params) { return std::make_unique<ManyLightIntegrator>(params, p); },
                        fmt::format("{} x {} x {} x {}, direct={}", p.generator, p.kernel, p.evaluator, p.compensation,
                                    p.direct)};
}

}  // namespace

const std::vector<IntegratorInfo>& integrator_table() {
  static const std::vector<IntegratorInfo> table = {
      preset("instant radiosity: random-walk VPLs, bounded point-VPL kernel, brute-force evaluation (§2-5)",
             {"ir", "random-walk", "point", "brute-force", "none", "nee"}),
      preset("Lightcuts: direct light as VPLs too, per-receiver cuts of a light tree by error bounds (§6.2)",
             {"lightcuts", "random-walk", "point", "lightcuts", "none", "vpl"}),
      preset("Stochastic Lightcuts (Yuksel 2019): bounded cuts, one light sampled per cluster (unbiased)",
             {"stochastic-lightcuts", "random-walk", "point", "stochastic-lightcuts", "none", "vpl"}),
      preset("Matrix Row-Column Sampling (Hasan 2007, §6.3): one global VPL clustering from a reduced matrix",
             {"mrcs", "random-walk", "point", "mrcs", "none", "vpl"}),
      preset("LightSlice (Ou 2011, §6.4): MRCS's global clusters refined per slice of receivers",
             {"lightslice", "random-walk", "point", "lightslice", "none", "vpl"}),
      preset("importance caching (Georgiev 2012, §6.6): VPLs sampled from nearby cached distributions by MIS",
             {"importance-caching", "random-walk", "point", "importance-caching", "none", "nee"}),
      preset("Multidimensional Lightcuts (Walter 2006, §6.5): one cut per pixel through gather tree x light tree",
             {"mdlc", "random-walk", "point", "mdlc", "none", "vpl"}),
      {"path", "reference path tracer: next-event estimation + MIS, Russian roulette (unbiased)", &create_path_tracer,
       ""},
  };
  return table;
}

}  // namespace ml
