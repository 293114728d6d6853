// VPLs from the camera (bidirectional instant radiosity, Segovia et al. 2006; §4.2.3 of the
// report). Camera sub-paths eye -> x1 -> z leave a VPL at z, their second vertex, lit by an
// explicit connection to a light point y; light paths leave VPLs as the random walk does. The
// two techniques both make first-bounce VPLs (y, z), so those are combined by multiple
// importance sampling with the balance heuristic over the densities of z:
//   light:  p_L(z | y) = p_dir(y -> z) |cos_z| / d^2              (N_L light paths)
//   camera: p_C(z) = (1 / N_C) sum_k p_bsdf(x1_k -> z) |cos_z| / d^2 V(x1_k, z)   (N_C camera rays)
// p_C is the density of z over all N_C camera sub-paths (a multi-sample estimator: each x1_k
// one technique), which is what makes the camera VPLs' flux right; both get flux
//   F(y, z) / (p(y) (N_L p_L + N_C p_C))
// where F is what arrives at z from y and p(y) the light's position density, the same in both
// (sample_li of a light chosen by power). Deeper light-path VPLs keep their random-walk flux.
// Lights without a position density (directional, environment) are left to the light paths.
//
// Parameters (CameraVPLOptions): vpls (light-path VPLs per pass), camera (camera sub-paths
// per pass), rr_depth (as random-walk).
#pragma once
#include <memory>
#include <vector>

#include "core/params.h"
#include "manylight/generate/generator.h"
#include "manylight/stages.h"

namespace ml {

struct CameraVPLOptions {
  size_t light_vpls = 1000;
  int camera_paths = 1000;
  int rr_depth = 1;
};

struct CameraVPLStats {
  uint64_t camera_rays = 0, camera_vpls = 0, light_vpls = 0, light_paths = 0, density_rays = 0;
  double camera_flux_share = 0;  // of the first-bounce VPLs' flux (luminance), after the weights
};

VPLSet generate_camera_vpls(const Scene& scene, const CameraVPLOptions& opt, const GenerateContext& ctx,
                            uint64_t& rays, CameraVPLStats& stats);

class CameraVPLGenerator final : public VPLGenerator {
 public:
  explicit CameraVPLGenerator(const CameraVPLOptions& o) : o_(o) {}
  VPLSet generate(const Scene& scene, const GenerateContext& ctx, uint64_t& rays) const override;
  std::string to_string() const override;
  size_t expected_vpls() const override { return o_.light_vpls + size_t(o_.camera_paths); }
  void add_stats(RenderStats& stats) const override;

 private:
  CameraVPLOptions o_;
  mutable CameraVPLStats last_;
};
std::unique_ptr<VPLGenerator> create_camera_vpl_generator(const ParamSet& params);
std::vector<StageParam> camera_vpl_params();

}  // namespace ml
