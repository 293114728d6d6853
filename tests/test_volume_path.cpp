// The volumetric path (integrators/volume_path.h): the Cycles reference of the fog-filled
// Cornell box, closed-form answers in a slab of homogeneous medium, and surface-only scenes
// untouched.
#include <gtest/gtest.h>

#include <cmath>

#include "core/image.h"
#include "image_test_util.h"
#include "integrators/path_tracer.h"
#include "io/loaders.h"
#include "render/render_loop.h"
#include "scene/media/grid_medium.h"

using namespace ml;

TEST(VolumePath, MatchesCyclesReferenceCornellFog) {
  // ../shared/references/cornell-fog (256^2, 8192 spp, box filter), compared on 32 x 32 pixels
  // each the mean of an 8 x 8 block of the reference (as the surface Cornell box test).
  const std::string shared = std::string(MANYLIGHT_SHARED_DIR);
  Image ref_full = read_image(shared + "/references/cornell-fog/reference.exr");
  ASSERT_EQ(ref_full.width, 256);
  const int n = 32;
  Image ref = test::box_downsample(ref_full, 256 / n);
  Scene s = load_scene(shared + "/scenes/cornell-fog/scene.xml");
  s.film.width = s.film.height = n;
  s.build();
  ASSERT_TRUE(s.has_media());
  ParamSet p;
  p.set("max_depth", "34", "test");
  PathTracer pt(p);
  RenderOptions opt;
  opt.spp = 512;
  RenderStats stats;
  Image img = render_scene(s, pt, opt, stats).image;
  ImageErrors e = compare_images(img, ref);
  RGB m = img.mean(), mr = ref.mean();
  std::printf("[cornell-fog 32x32, %d spp] relMSE %.3e, mean ratio %.4f %.4f %.4f\n", opt.spp, e.rel_mse, m.r / mr.r,
              m.g / mr.g, m.b / mr.b);
  // Our noise here: relMSE ~1.1e-2 at 512 spp (6.8e-4 at 8192, mean ratio 1.001-1.002); a
  // missing transmittance factor in the MIS weights (a 1.3% darker image) or a wrong phase
  // convention moves the mean by more than 1.5%.
  EXPECT_LT(e.rel_mse, 2e-2) << "relMSE " << e.rel_mse;
  RGB mm = test::masked_mean(img, ref, 0.8f), mmr = test::masked_mean(ref, ref, 0.8f);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(m[c] / mr[c], 1.0, 0.015) << "channel " << c;
    EXPECT_NEAR(mm[c] / mmr[c], 1.0, 0.015) << "channel " << c << ", away from the light";
  }
}

namespace {

// Cornell-fog's medium as a grid of constant density 1 (scale sigma_t) whose majorant is twice
// that: a far corner voxel of density 2, outside the fog box, so that inside it every tentative
// collision is null with probability 1/2 (delta tracking with null collisions, ratio tracking
// in next-event estimation, their MIS factors) while the medium is the homogeneous one.
MediumRef fog_as_grid(const Medium& fog) {
  const int n = 8;
  std::vector<float> v(size_t(n * n * n), 1.f);
  v[0] = 2.f;
  Transform box = Transform::translate(Vec3(-3.f, -2.f, -3.f)) * Transform::scale(Vec3(6.f));
  MediumProperties mp = fog.at(Vec3(0.f));
  RGB sigma_t = mp.sigma_t();
  return std::make_shared<GridMedium>(GridVolume(n, n, n, 1, v, box, true), sigma_t, mp.sigma_s / sigma_t,
                                      fog.phase());
}

}  // namespace

TEST(VolumePath, HeterogeneousTrackingMatchesCyclesReferenceCornellFog) {
  const std::string shared = std::string(MANYLIGHT_SHARED_DIR);
  Image ref = test::box_downsample(read_image(shared + "/references/cornell-fog/reference.exr"), 8);
  Scene s = load_scene(shared + "/scenes/cornell-fog/scene.xml");
  ASSERT_EQ(s.media.size(), 1u);
  s.media[0] = fog_as_grid(*s.media[0]);
  ASSERT_NEAR(s.media[0]->at(Vec3(0.f, 1.f, 0.f)).sigma_t().r, 0.88f, 1e-5f);
  ASSERT_NEAR(s.media[0]->majorant(Ray{Vec3(0.f, 1.f, 0.f), Vec3(0.f, 0.f, 1.f)}, 0.f, 1.f).sigma_maj.r, 1.76f, 1e-5f);
  s.film.width = s.film.height = 32;
  s.build();
  ParamSet p;
  p.set("max_depth", "34", "test");
  PathTracer pt(p);
  RenderOptions opt;
  opt.spp = 512;
  RenderStats stats;
  Image img = render_scene(s, pt, opt, stats).image;
  ImageErrors e = compare_images(img, ref);
  RGB m = img.mean(), mr = ref.mean();
  std::printf("[cornell-fog as a grid, 32x32, %d spp] relMSE %.3e, mean ratio %.4f %.4f %.4f\n", opt.spp, e.rel_mse,
              m.r / mr.r, m.g / mr.g, m.b / mr.b);
  EXPECT_LT(e.rel_mse, 3e-2) << "relMSE " << e.rel_mse;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[c] / mr[c], 1.0, 0.015) << "channel " << c;
}

TEST(VolumePath, LightTreeSamplerInMedia) {
  // Next-event estimation from medium vertices picks lights from the light tree without a
  // normal. Cornell-fog has one light: wherever the tree lets it shine (all but the points its
  // bounds prove unlit) it picks it with probability 1, as the power sampler does, with the
  // same random numbers: the two images must agree (a zero pmf where light arrives, or a pmf
  // inconsistent with sample(), would darken or brighten the tree's).
  Scene s = load_scene(std::string(MANYLIGHT_SHARED_DIR) + "/scenes/cornell-fog/scene.xml");
  s.film.width = s.film.height = 16;
  s.build();
  auto render = [&](const char* sampler) {
    ParamSet p;
    p.set("light_sampler", sampler, "test");
    p.set("max_depth", "4", "test");
    PathTracer pt(p);
    RenderOptions opt;
    opt.spp = 64;
    RenderStats st;
    return render_scene(s, pt, opt, st).image;
  };
  Image power = render("power"), tree = render("stochastic-lightcuts");
  RGB mt = tree.mean(), mp = power.mean();
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(mt[c] / mp[c], 1.0, 1e-3) << c;
  EXPECT_LT(compare_images(tree, power).rel_mse, 1e-5);
}
