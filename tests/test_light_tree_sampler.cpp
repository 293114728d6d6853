// The path tracer's light-tree sampler (Stochastic Lightcuts with a one-cluster cut; pbrt-v4
// BVHLightSampler): the probability sample() returns equals pmf() (pbrt lightsamplers_test
// style: many samples from fixed receivers, frequencies against the pmf), and the path tracer
// with it converges to the same image as with the power sampler on a many-light scene.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.h"
#include "integrators/path_tracer.h"
#include "io/loaders.h"
#include "render/render_loop.h"
#include "scene/bsdfs.h"
#include "scene/light_tree_sampler.h"
#include "scene/lights.h"
#include "scene/texture.h"

using namespace ml;

namespace {

TriangleMesh quad(const Vec3& c, const Vec3& u, const Vec3& v, const char* name) {
  TriangleMesh m;
  m.name = name;
  m.positions = {c - u - v, c + u - v, c + u + v, c - u + v};
  m.indices = {0, 1, 2, 0, 2, 3};  // face normal along cross(u, v)
  return m;
}

// A floor and a back wall lit by 40 small one-sided emitters of varied power and orientation,
// a point light, a spot light and a dim constant environment.
Scene many_lights(int size) {
  Scene s;
  s.source = "many-light test scene";
  s.bsdfs.push_back(make_diffuse(constant_texture(RGB(0.6f))));
  s.bsdfs.push_back(make_diffuse(constant_texture(RGB(0.f))));
  s.meshes.push_back(quad(Vec3(0, 0, 0), Vec3(0, 0, 3), Vec3(3, 0, 0), "floor"));  // normal +y
  s.meshes.back().bsdf = 0;
  s.meshes.push_back(quad(Vec3(0, 1.5f, -3), Vec3(3, 0, 0), Vec3(0, 1.5f, 0), "wall"));  // normal +z
  s.meshes.back().bsdf = 0;
  PCG32 rng(3, 1);
  for (int i = 0; i < 40; ++i) {
    Vec3 c(rng.next_float() * 5.f - 2.5f, 0.8f + rng.next_float() * 1.6f, rng.next_float() * 5.f - 2.8f);
    Vec3 n = normalize(Vec3(rng.next_float() - 0.5f, -1.f + 0.8f * rng.next_float(), rng.next_float() - 0.5f));
    if (i % 7 == 0) n = -n;  // a few face up, away from the floor
    Frame f = Frame::from_normal(n);
    float r = 0.05f + 0.1f * rng.next_float();
    TriangleMesh m = quad(c, f.s * r, f.t * r, "emitter");
    if (dot(cross(f.s, f.t), n) < 0.f) std::swap(m.indices[1], m.indices[2]), std::swap(m.indices[4], m.indices[5]);
    m.bsdf = 1;
    m.light = int(s.lights.size());
    RGB L = RGB(0.5f + 4.f * rng.next_float(), 0.5f + 4.f * rng.next_float(), 0.5f + 4.f * rng.next_float()) *
            (i % 5 == 0 ? 10.f : 1.f);
    s.lights.push_back(make_area_light(m, L));
    s.meshes.push_back(std::move(m));
  }
  s.lights.push_back(make_point_light(Vec3(1.f, 1.2f, 0.5f), RGB(2.f)));
  s.lights.push_back(make_spot_light(Transform::lookat(Vec3(-1.f, 2.f, 0.f), Vec3(-1.f, 0.f, -0.5f), Vec3(0, 0, 1)),
                                     RGB(3.f), 30.f, 20.f));
  s.lights.push_back(make_constant_light(RGB(0.05f)));
  s.film.width = s.film.height = size;
  s.camera.world_from_camera = Transform::lookat(Vec3(0, 2.5f, 5.f), Vec3(0, 0.5f, -0.5f), Vec3(0, 1, 0));
  s.camera.fov_deg = 60;
  s.build();
  return s;
}

}  // namespace

TEST(LightTreeSampler, SampledFrequenciesMatchThePmf) {
  Scene s = many_lights(8);
  LightTreeSampler t;
  t.build(s);
  EXPECT_EQ(t.node_count(), 2 * 42 - 1);  // 40 area + point + spot; the environment apart
  const std::vector<std::pair<Vec3, Vec3>> receivers = {
      {Vec3(0.1f, 0.f, 0.2f), Vec3(0, 1, 0)},       // on the floor
      {Vec3(-1.5f, 1.f, -3.f), Vec3(0, 0, 1)},      // on the wall
      {Vec3(0.3f, 1.2f, -0.7f), Vec3(0.f)},         // in the air, no normal (a medium point)
      {Vec3(2.f, 3.f, 1.f), normalize(Vec3(1, 1, 0))}};
  const int n = 200000;
  PCG32 rng(9, 2);
  for (const auto& [p, nn] : receivers) {
    std::vector<int> count(s.lights.size(), 0);
    double pmf_sum = 0;
    for (size_t l = 0; l < s.lights.size(); ++l) pmf_sum += t.pmf(p, nn, int(l));
    // Below 1 where the descent can reach a node whose children both have importance 0 (the
    // parent's bound was looser): sample() then fails, as pbrt's does, exactly that often.
    EXPECT_LE(pmf_sum, 1.0 + 1e-4);
    EXPECT_GT(pmf_sum, 0.5);
    int failed = 0;
    for (int k = 0; k < n; ++k) {
      float pmf = 0;
      int l = t.sample(p, nn, rng.next_float(), &pmf);
      if (l < 0) {
        ++failed;
        continue;
      }
      ++count[size_t(l)];
      EXPECT_NEAR(pmf, t.pmf(p, nn, l), 1e-5f * pmf) << "the returned pmf is pmf()'s";
    }
    const double q_fail = std::max(0.0, 1.0 - pmf_sum);
    EXPECT_NEAR(double(failed) / n, q_fail, 5 * std::sqrt(q_fail * (1 - q_fail) / n) + 2e-5);
    for (size_t l = 0; l < s.lights.size(); ++l) {
      const double q = t.pmf(p, nn, int(l)), f = double(count[l]) / n;
      const double sigma = std::sqrt(q * (1 - q) / n);
      EXPECT_NEAR(f, q, 5 * sigma + 2e-5) << "light " << l;
    }
  }
  // A receiver right behind a one-sided emitter gets importance 0 from it: never sampled.
  const TriangleMesh& m0 = s.meshes[2];
  ASSERT_EQ(m0.light, 0);
  const Vec3 c0 = (m0.positions[0] + m0.positions[2]) * 0.5f;
  const Vec3 n0 = normalize(cross(m0.positions[1] - m0.positions[0], m0.positions[2] - m0.positions[0]));
  EXPECT_EQ(t.pmf(c0 - n0 * 2.f, n0, 0), 0.f);
  EXPECT_GT(t.pmf(c0 + n0 * 2.f, -n0, 0), 0.f);
}

TEST(LightTreeSampler, PathTracerConvergesToThePowerSamplersImage) {
  Scene s = many_lights(16);
  auto render = [&](const char* sampler, int spp, uint64_t seed) {
    ParamSet p;
    p.set("light_sampler", sampler, "test");
    p.set("max_depth", "3", "test");
    PathTracer pt(p);
    RenderOptions opt;
    opt.spp = spp;
    opt.seed = seed;
    RenderStats st;
    return render_scene(s, pt, opt, st).image;
  };
  Image ref = render("power", 2048, 1);
  Image tree = render("stochastic-lightcuts", 512, 2), power = render("power", 512, 3);
  double e_tree = compare_images(tree, ref).rel_mse, e_power = compare_images(power, ref).rel_mse;
  RGB mt = tree.mean(), mr = ref.mean();
  std::printf("[light tree] relMSE vs 2048-spp power image at 512 spp: tree %.5f, power %.5f; means tree %.4f, "
              "power %.4f, reference %.4f\n",
              e_tree, e_power, double(mt.luminance()), double(power.mean().luminance()), double(mr.luminance()));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(mt[c] / mr[c], 1.0, 0.02) << c;
  // Same image: the tree's error against the power reference is no worse than the power
  // sampler's own at equal spp (it samples the lights that matter more often).
  EXPECT_LT(e_tree, e_power * 1.1);
  ParamSet bad;
  bad.set("light_sampler", "uniform", "test");
  EXPECT_THROW(PathTracer{bad}, Error);
}

TEST(LightTreeSampler, ModernHallMatchesThePowerSampler) {
  Scene s = load_scene(std::string(MANYLIGHT_SHARED_DIR) + "/scenes/modern-hall/scene.xml");
  s.film.width = s.film.height = 12;
  // The surface path (the glass's absorbing interior off): the thresholds below were set on its
  // noise; the light tree in the volumetric path is checked by VolumePath.LightTreeSamplerInMedia.
  s.media.clear();
  for (TriangleMesh& m : s.meshes) m.interior = m.exterior = -1, m.medium_transition = false;
  s.build();
  auto render = [&](const char* sampler, int spp, uint64_t seed) {
    ParamSet p;
    p.set("light_sampler", sampler, "test");
    p.set("max_depth", "3", "test");
    PathTracer pt(p);
    RenderOptions opt;
    opt.spp = spp;
    opt.seed = seed;
    RenderStats st;
    return render_scene(s, pt, opt, st).image;
  };
  Image ref = render("power", 1024, 1), tree = render("stochastic-lightcuts", 256, 2),
        power = render("power", 256, 3);
  double e_tree = compare_images(tree, ref).rel_mse, e_power = compare_images(power, ref).rel_mse;
  RGB mt = tree.mean(), mr = ref.mean();
  std::printf("[light tree] modern-hall 12x12, max_depth 3: relMSE vs 1024-spp power at 256 spp: tree %.5f, power "
              "%.5f; means tree %.4f, power %.4f, reference %.4f\n",
              e_tree, e_power, double(mt.luminance()), double(power.mean().luminance()), double(mr.luminance()));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(mt[c] / mr[c], 1.0, 0.03) << c;
  EXPECT_LT(e_tree, e_power * 1.2);
}
