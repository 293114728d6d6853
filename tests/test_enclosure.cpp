// SceneEnclosure (scene/enclosure.h): which bounding-box faces geometry closes, and that every
// direction it calls blocked is blocked for real (shadow rays), on a synthetic box and on the
// Sponza atrium; instant radiosity with the culling still matches the path tracer.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/rng.h"
#include "integrators/many_light.h"
#include "integrators/path_tracer.h"
#include "io/loaders.h"
#include "core/sampling.h"
#include "manylight/evaluate/lightcut_bounds.h"
#include "manylight/evaluate/lightcuts.h"
#include "manylight/kernel/point_vpl.h"
#include "render/render_loop.h"
#include "scene/bsdfs.h"
#include "scene/lights.h"
#include "lightcuts_test_util.h"

using namespace ml;

namespace {

// Face f of the unit cube (f = 2 axis + side) as an n x n grid of quads, wound outward.
void add_face(TriangleMesh& m, int f, int n) {
  const int a = f / 2, u = (a + 1) % 3, v = (a + 2) % 3;
  const bool high = f % 2;
  const uint32_t base = uint32_t(m.positions.size());
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      Vec3 p;
      p[a] = high ? 1.f : 0.f;
      p[u] = float(i) / float(n);
      p[v] = float(j) / float(n);
      m.positions.push_back(p);
    }
  auto id = [&](int i, int j) { return base + uint32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      // (u, v, a) is right-handed: counter-clockwise in (u, v) faces +a.
      uint32_t q[4] = {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)};
      if (high) m.indices.insert(m.indices.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
      else m.indices.insert(m.indices.end(), {q[0], q[2], q[1], q[0], q[3], q[2]});
    }
}

TriangleMesh cube(int n, int skip_face = -1) {
  TriangleMesh m;
  m.name = "cube";
  m.bsdf = 0;
  for (int f = 0; f < 6; ++f)
    if (f != skip_face) add_face(m, f, n);
  return m;
}

AABB unit_box() {
  AABB b;
  b.expand(Vec3(0.f));
  b.expand(Vec3(1.f));
  return b;
}

constexpr float kTol = 1e-5f;

}  // namespace

TEST(Enclosure, TiledFacesAreClosedAndHolesTJunctionsOrOverlapsOpenThem) {
  const AABB box = unit_box();
  {
    std::vector<TriangleMesh> ms = {cube(2)};
    for (int f = 0; f < 6; ++f) EXPECT_TRUE(face_is_tiled(ms, box, f, kTol)) << "face " << f;
    EXPECT_EQ(SceneEnclosure::find(ms, box).to_string(), "-x +x -y +y -z +z");
  }
  {  // A hole: one triangle of the top (+y, face 3) missing.
    TriangleMesh m = cube(3);
    std::vector<uint32_t> idx;
    bool dropped = false;
    for (size_t t = 0; t < m.triangle_count(); ++t) {
      bool top = true;
      for (int k = 0; k < 3; ++k) top = top && m.positions[m.indices[3 * t + size_t(k)]].y == 1.f;
      const Vec3 c = (m.positions[m.indices[3 * t]] + m.positions[m.indices[3 * t + 1]] + m.positions[m.indices[3 * t + 2]]) / 3.f;
      if (top && !dropped && std::abs(c.x - 0.5f) < 0.2f && std::abs(c.z - 0.5f) < 0.2f) {
        dropped = true;
        continue;
      }
      idx.insert(idx.end(), m.indices.begin() + long(3 * t), m.indices.begin() + long(3 * t + 3));
    }
    ASSERT_TRUE(dropped);
    m.indices = idx;
    std::vector<TriangleMesh> ms = {m};
    EXPECT_FALSE(face_is_tiled(ms, box, 3, kTol));
    EXPECT_EQ(SceneEnclosure::find(ms, box).to_string(), "-x +x -y -z +z");
  }
  {  // An overlap: one triangle twice.
    TriangleMesh m = cube(2);
    m.indices.insert(m.indices.end(), m.indices.begin(), m.indices.begin() + 3);
    std::vector<TriangleMesh> ms = {m};
    EXPECT_FALSE(face_is_tiled(ms, box, 0, kTol));  // the first triangles are face -x
    EXPECT_TRUE(face_is_tiled(ms, box, 1, kTol));
  }
  {  // A T-junction on the bottom (face 2, u = z, v = x): one tall quad beside two small ones.
    TriangleMesh m = cube(2, 2);
    const uint32_t b = uint32_t(m.positions.size());
    auto P = [](float z, float x) { return Vec3(x, 0.f, z); };
    m.positions.insert(m.positions.end(), {P(0, 0), P(0.5f, 0), P(0.5f, 1), P(0, 1), P(1, 0), P(1, 0.5f),
                                           P(0.5f, 0.5f), P(1, 1)});
    // Left half [0, 0.5] x [0, 1] as one quad; right half as two, with (0.5, 0.5) on the left quad's edge.
    m.indices.insert(m.indices.end(), {b + 0, b + 2, b + 1, b + 0, b + 3, b + 2,              // left
                                       b + 1, b + 5, b + 4, b + 1, b + 6, b + 5,              // right, bottom
                                       b + 6, b + 7, b + 5, b + 6, b + 2, b + 7});            // right, top
    std::vector<TriangleMesh> ms = {m};
    EXPECT_FALSE(face_is_tiled(ms, box, 2, kTol));
    EXPECT_TRUE(face_is_tiled(ms, box, 3, kTol));
  }
  {  // Mixed orientation: one triangle of the bottom face wound the other way.
    TriangleMesh m = cube(2);
    for (size_t t = 0; t < m.triangle_count(); ++t) {
      const Vec3 &p0 = m.positions[m.indices[3 * t]], &p1 = m.positions[m.indices[3 * t + 1]],
                 &p2 = m.positions[m.indices[3 * t + 2]];
      if (p0.y == 0.f && p1.y == 0.f && p2.y == 0.f) {
        std::swap(m.indices[3 * t + 1], m.indices[3 * t + 2]);
        break;
      }
    }
    std::vector<TriangleMesh> ms = {m};
    EXPECT_FALSE(face_is_tiled(ms, box, 2, kTol));
  }
  {  // Partial cover, and a strip left open along a side: the bottom tiled only up to x = 0.5,
     // then up to x = 0.999 (a 1e-3 gap, beyond the tolerance).
    for (float reach : {0.5f, 0.999f}) {
      TriangleMesh m = cube(2, 2);
      const uint32_t b = uint32_t(m.positions.size());
      m.positions.insert(m.positions.end(), {Vec3(0, 0, 0), Vec3(reach, 0, 0), Vec3(reach, 0, 1), Vec3(0, 0, 1)});
      m.indices.insert(m.indices.end(), {b, b + 1, b + 2, b, b + 2, b + 3});  // faces -y
      std::vector<TriangleMesh> ms = {m};
      EXPECT_FALSE(face_is_tiled(ms, box, 2, kTol)) << reach;
    }
  }
  {  // The scene's own tolerance is a few ulps of the coordinates: far from the origin, a
     // 100-unit box whose +x wall stops 9 cm above the floor leaves that face open.
    TriangleMesh m = cube(1);
    for (Vec3& p : m.positions) {
      if (p.x == 1.f && p.y == 0.f) p.y = 0.0009f;
      p = Vec3(10000.f + 100.f * p.x, 100.f * p.y, 100.f * p.z);
    }
    std::vector<TriangleMesh> ms = {m};
    const SceneEnclosure e = SceneEnclosure::find(ms, m.bounds());
    EXPECT_FALSE(e.closed(1)) << e.to_string();
    EXPECT_FALSE(e.blocks(Vec3(10050.f, 20.f, 50.f), normalize(Vec3(50.f, -19.955f, 0.f))));
  }
  {  // A vertex off the plane by a few ulps stays on it; by 1e-3 it does not.
    for (float off : {4e-7f, 1e-3f}) {
      TriangleMesh m = cube(2);
      for (Vec3& p : m.positions)
        if (p.y == 0.f && p.x == 0.5f && p.z == 0.5f) p.y = off;
      std::vector<TriangleMesh> ms = {m};
      EXPECT_EQ(face_is_tiled(ms, box, 2, kTol), off < kTol) << off;
    }
  }
}

TEST(Enclosure, BlocksOnlyWhatLeavesThroughClosedFaces) {
  const std::vector<TriangleMesh> ms = {cube(2, 3)};  // open at the top (+y)
  const SceneEnclosure e = SceneEnclosure::find(ms, unit_box());
  ASSERT_EQ(e.to_string(), "-x +x -y -z +z");
  const Vec3 c(0.5f, 0.5f, 0.5f);
  EXPECT_TRUE(e.blocks(c, Vec3(0, -1, 0)));
  EXPECT_TRUE(e.blocks(c, Vec3(1, 0, 0)));  // horizontal: the side wall
  EXPECT_FALSE(e.blocks(c, Vec3(0, 1, 0)));
  // Slightly up from near the floor: it meets the +x wall at y = 0.15, far below the opening.
  EXPECT_TRUE(e.blocks(Vec3(0.5f, 0.1f, 0.5f), normalize(Vec3(1, 0.1f, 0))));
  // Steeply up from near the top: out through the opening.
  EXPECT_FALSE(e.blocks(Vec3(0.5f, 0.9f, 0.5f), normalize(Vec3(1, 1, 0))));
  // A box of directions spanning the horizon: the upper ones reach the opening.
  EXPECT_FALSE(e.blocks(c, Vec3(0.5f, -0.5f, -0.1f), Vec3(0.7f, 0.6f, 0.1f)));
  // A box of directions holding the origin is every direction.
  EXPECT_FALSE(e.blocks(c, Vec3(-0.1f, -1, -0.1f), Vec3(0.1f, 0.1f, 0.1f)));
  // On the floor itself (nearer than the margin) the floor gives no guarantee.
  EXPECT_FALSE(e.blocks(Vec3(0.5f, 0.f, 0.5f), Vec3(0, -1, 0)));
  // Outside the box: no claim.
  EXPECT_FALSE(e.blocks(Vec3(0.5f, 1.5f, 0.5f), Vec3(0, -1, 0)));
  // A box of receivers (multidimensional Lightcuts' gather clusters).
  EXPECT_TRUE(e.blocks(Vec3(0.2f, 0.2f, 0.2f), Vec3(0.8f, 0.8f, 0.8f), Vec3(-0.3f, -1, -0.3f), Vec3(0.3f, -0.5f, 0.3f)));
  EXPECT_FALSE(e.blocks(Vec3(0.2f, 0.2f, 0.2f), Vec3(0.8f, 0.8f, 0.8f), Vec3(0.9f, 0.3f, -0.1f), Vec3(1, 0.5f, 0.1f)));
  // With no closed face nothing is blocked.
  EXPECT_FALSE(SceneEnclosure().blocks(c, Vec3(0, -1, 0)));
}

namespace {

// For random receivers and random boxes of directions: every direction of a box that
// blocks() calls blocked is occluded by the scene (a shadow ray from the receiver's offset
// origin). Returns how many boxes were called blocked.
int check_blocked_against_rays(const Scene& s, const std::vector<Receiver>& rs, int boxes_per_receiver) {
  int blocked = 0, checked_rays = 0;
  PCG32 rng(7, 3);
  for (size_t i = 0; i < rs.size(); ++i) {
    const Receiver& r = rs[i];
    // Single directions (the kernels' and the path tracer's test).
    const SceneEnclosure::View view = s.enclosure().view(r.si.p);
    for (int k = 0; k < boxes_per_receiver; ++k) {
      const Vec3 w = square_to_uniform_sphere(Vec2(rng.next_float(), rng.next_float()));
      if (!s.enclosure().blocks(view, w)) continue;
      ++blocked;
      const Vec3 o = dot(w, r.si.ng) > 0.f ? r.origin_front : r.origin_back;
      ++checked_rays;
      EXPECT_TRUE(s.occluded(Ray{o, w, 0.f, kInfinity})) << "receiver " << i << ", single direction";
    }
    for (int k = 0; k < boxes_per_receiver; ++k) {
      const Vec3 d = square_to_uniform_sphere(Vec2(rng.next_float(), rng.next_float()));
      const float h = 0.3f * rng.next_float() * rng.next_float();
      const Vec3 lo = d - Vec3(h), hi = d + Vec3(h);
      if (!s.enclosure().blocks(r.si.p, lo, hi)) continue;
      ++blocked;
      for (int m = 0; m < 16; ++m) {
        Vec3 w(lo.x + (hi.x - lo.x) * rng.next_float(), lo.y + (hi.y - lo.y) * rng.next_float(),
               lo.z + (hi.z - lo.z) * rng.next_float());
        if (m < 8) w = Vec3(m & 1 ? hi.x : lo.x, m & 2 ? hi.y : lo.y, m & 4 ? hi.z : lo.z);  // the corners
        if (!(length(w) > 0.f)) continue;
        w = normalize(w);
        const Vec3 o = dot(w, r.si.ng) > 0.f ? r.origin_front : r.origin_back;
        ++checked_rays;
        EXPECT_TRUE(s.occluded(Ray{o, w, 0.f, kInfinity}))
            << "receiver " << i << " at " << r.si.p.x << " " << r.si.p.y << " " << r.si.p.z << ", direction "
            << w.x << " " << w.y << " " << w.z;
      }
    }
  }
  EXPECT_GT(checked_rays, 0);
  return blocked;
}

Scene open_top_box() {
  Scene s;
  s.source = "open-top box";
  s.bsdfs.push_back(make_twosided(make_diffuse(constant_texture(RGB(0.6f, 0.5f, 0.4f)))));
  s.meshes.push_back(cube(2, 3));
  // A block standing on the floor (no bottom face: it would overlap the floor's tiles), so
  // that some receivers face the walls.
  TriangleMesh b = cube(1, 2);
  for (Vec3& p : b.positions) p = Vec3(0.3f + 0.3f * p.x, 0.4f * p.y, 0.35f + 0.3f * p.z);
  s.meshes.push_back(b);
  s.lights.push_back(make_constant_light(RGB(1.f, 0.9f, 0.8f)));
  s.film.width = s.film.height = 12;
  // Looking down into the box from above its opening.
  s.camera.world_from_camera = Transform::lookat(Vec3(0.5f, 1.9f, 1.25f), Vec3(0.5f, 0.3f, 0.45f), Vec3(0, 1, 0));
  s.camera.fov_deg = 45;
  s.build();
  return s;
}

}  // namespace

TEST(Enclosure, EveryBlockedDirectionIsOccludedInABoxAndInSponza) {
  {
    const Scene s = open_top_box();
    ASSERT_EQ(s.enclosure().to_string(), "-x +x -y -z +z");
    const std::vector<Receiver> rs = lightcuts_test::camera_receivers(s);
    ASSERT_GT(rs.size(), 100u);
    const int blocked = check_blocked_against_rays(s, rs, 200);
    EXPECT_GT(blocked, 2000) << "too few blocked boxes for the test to mean anything";
  }
  {
    Scene s = load_scene(std::string(MANYLIGHT_SHARED_DIR) + "/scenes/sponza-dabrovic/scene.xml");
    s.film.width = 32;
    s.film.height = 18;
    s.build();
    ASSERT_EQ(s.enclosure().to_string(), "-x +x -y -z +z");
    const std::vector<Receiver> rs = lightcuts_test::camera_receivers(s);
    ASSERT_GT(rs.size(), 500u);
    const int blocked = check_blocked_against_rays(s, rs, 40);
    EXPECT_GT(blocked, 5000);
  }
}

namespace {

Image render_with(const Scene& s, Integrator& integ, int spp, uint64_t seed, RenderStats& st) {
  RenderOptions opt;
  opt.spp = integ.total_spp(spp, true);
  opt.seed = seed;
  return render_scene(s, integ, opt, st).image;
}

// The same geometry with every face left open: one triangle of the floor twice (an overlap)
// and the side walls' first triangles twice. Occlusion is unchanged; the culling is off.
Scene open_top_box_without_enclosure() {
  Scene s = open_top_box();
  TriangleMesh& m = s.meshes[0];
  const size_t per_face = m.indices.size() / 5;
  for (size_t f = 0; f < 5; ++f)
    m.indices.insert(m.indices.end(), m.indices.begin() + long(f * per_face), m.indices.begin() + long(f * per_face + 3));
  s.build();
  return s;
}

}  // namespace

// The culled directions carry nothing. With the same seed, the path tracer and instant
// radiosity (which skip those shadow rays) give the very same image as on the same geometry
// without the culling, with fewer shadow rays; and instant radiosity agrees with the path
// tracer.
TEST(Enclosure, CullingChangesNoImageAndSavesShadowRays) {
  const Scene with = open_top_box(), without = open_top_box_without_enclosure();
  ASSERT_EQ(with.enclosure().to_string(), "-x +x -y -z +z");
  ASSERT_EQ(without.enclosure().to_string(), "none");
  ParamSet pp;
  PathTracer pt(pp);
  ParamSet p;
  p.set("vpls", "400", "test");
  p.set("passes", "64", "test");
  p.set("direct", "vpl", "test");
  p.set("clamping", "0", "test");
  ManyLightIntegrator ir(p);
  struct Case {
    Integrator* integ;
    int spp;
    const char* name;
  };
  RGB means[2];
  for (const Case& c : {Case{&pt, 256, "path"}, Case{&ir, 1, "ir"}}) {
    RenderStats a, b;
    const Image ia = render_with(with, *c.integ, c.spp, 5, a), ib = render_with(without, *c.integ, c.spp, 5, b);
    ASSERT_EQ(ia.pixels.size(), ib.pixels.size());
    size_t differ = 0;
    for (size_t i = 0; i < ia.pixels.size(); ++i)
      differ += std::memcmp(&ia.pixels[i], &ib.pixels[i], sizeof(RGB)) != 0;
    EXPECT_EQ(differ, 0u) << c.name;
    EXPECT_LT(a.shadow_rays.load(), b.shadow_rays.load() * 9 / 10) << c.name << ": the culling saved too few rays";
    means[c.integ == &pt ? 0 : 1] = ia.mean();
  }
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(means[1][c], means[0][c], 0.03f * means[0][c]) << "channel " << c;
}

// Boxes of receivers (multidimensional Lightcuts' gather clusters): whenever blocks() claims a
// box of points against a box of directions, rays from points all over the receiver box in
// directions all over the direction box are occluded.
TEST(Enclosure, BlockedBoxesOfReceiversAreOccluded) {
  const Scene s = open_top_box();
  PCG32 rng(11, 2);
  int claimed = 0;
  for (int k = 0; k < 4000; ++k) {
    Vec3 c(rng.next_float(), rng.next_float(), rng.next_float()), e(0.2f * rng.next_float(), 0.2f * rng.next_float(),
                                                                     0.2f * rng.next_float());
    const Vec3 x_lo = vmax(c - e, Vec3(0.01f)), x_hi = vmin(c + e, Vec3(0.99f));
    const Vec3 d = square_to_uniform_sphere(Vec2(rng.next_float(), rng.next_float()));
    const float h = 0.3f * rng.next_float();
    const Vec3 d_lo = d - Vec3(h), d_hi = d + Vec3(h);
    if (!s.enclosure().blocks(x_lo, x_hi, d_lo, d_hi)) continue;
    ++claimed;
    for (int m = 0; m < 8; ++m) {
      const Vec3 x(x_lo.x + (x_hi.x - x_lo.x) * (m & 1 ? 1.f : rng.next_float()),
                   x_lo.y + (x_hi.y - x_lo.y) * (m & 2 ? 1.f : rng.next_float()),
                   x_lo.z + (x_hi.z - x_lo.z) * (m & 4 ? 0.f : rng.next_float()));
      Vec3 w(d_lo.x + (d_hi.x - d_lo.x) * rng.next_float(), d_lo.y + (d_hi.y - d_lo.y) * rng.next_float(),
             d_lo.z + (d_hi.z - d_lo.z) * rng.next_float());
      if (m < 4) w = Vec3(m & 1 ? d_hi.x : d_lo.x, m & 2 ? d_lo.y : d_hi.y, m & 1 ? d_lo.z : d_hi.z);
      if (!(length(w) > 0.f)) continue;
      // Points inside the box's open volume; the block stands in it, so skip points inside the block.
      if (x.x > 0.3f && x.x < 0.6f && x.y < 0.4f && x.z > 0.35f && x.z < 0.65f) continue;
      EXPECT_TRUE(s.occluded(Ray{x, normalize(w), 0.f, kInfinity}))
          << "box " << k << " point " << x.x << " " << x.y << " " << x.z;
    }
  }
  EXPECT_GT(claimed, 300);
}

namespace {

// Lightcuts and the point kernel, prepared on the open-top box's VPLs.
struct BoxLightcuts {
  Scene s = open_top_box();
  VPLSet vpls = lightcuts_test::make_vpls(s, 3000, 4);
  LightcutsEvaluator lc{LightcutsOptions{}};
  PointVPLKernel kernel{kInfinity, kInfinity};
  BoxLightcuts() {
    lc.prepare(s, vpls);
    kernel.prepare(s, vpls);
  }
};

}  // namespace

// At the call site: a directional light-tree node that Lightcuts' bound culls only because of
// the enclosure holds no light whose shadow ray from the receiver escapes.
TEST(Enclosure, LightcutsCullsOnlyDirectionalClustersWhoseEveryLightIsOccluded) {
  const BoxLightcuts f;
  const Scene& s = f.s;
  const VPLSet& vpls = f.vpls;
  const PointVPLKernel& kernel = f.kernel;
  const LightTree& t = f.lc.tree();
  ASSERT_NE(t.root(LightTreeKind::Directional), LightTree::kNone);
  int culled = 0;
  for (const Receiver& r : lightcuts_test::camera_receivers(s)) {
    const ReceiverBounds with = make_receiver_bounds(s, r, kernel), without = make_receiver_bounds(r, kernel);
    ASSERT_NE(with.enclosure, nullptr);
    const uint32_t root = t.root(LightTreeKind::Directional);
    for (uint32_t i = root; i < t.subtree_end(root); ++i) {
      if (t.is_leaf(i) || !(cluster_bound(without, t, i) > 0.f) || cluster_bound(with, t, i) > 0.f) continue;
      ++culled;
      for (uint32_t j = i; j < t.subtree_end(i); ++j) {
        if (!t.is_leaf(j)) continue;
        const Vec3 w = -vpls.vpls[t.rep(j)].normal();  // toward the environment
        const Vec3 o = dot(w, r.si.ng) > 0.f ? r.origin_front : r.origin_back;
        EXPECT_TRUE(s.occluded(Ray{o, w, 0.f, kInfinity})) << "node " << i << " light " << t.rep(j);
      }
    }
  }
  EXPECT_GT(culled, 1000);
}

// The point-VPL kernel's prepared paths give what eval() gives from the VPL record, on a scene
// with glossy VPLs (rough-plastic floor, principled box): bitwise for glossy VPLs (their frame,
// incident direction and textures cached), to rounding for the Lambertian fast path.
TEST(PointVPLKernel, PreparedEntriesEqualEvalFromTheRecord) {
  const Scene s = lightcuts_test::mixed_scene(8, true);
  const VPLSet vpls = lightcuts_test::make_vpls(s, 2000, 6);
  for (float b : {kInfinity, 5.f}) {
    PointVPLKernel kernel(b, kInfinity);
    kernel.prepare(s, vpls);
    size_t glossy = 0, valid = 0;
    for (const Receiver& r : lightcuts_test::camera_receivers(s)) {
      for (size_t j = 0; j < vpls.size(); ++j) {
        const KernelEval a = kernel.eval_index(s, r, vpls, j), e = kernel.eval(s, r, vpls.vpls[j]);
        ASSERT_EQ(a.valid(), e.valid()) << j;
        if (!a.valid()) continue;
        ++valid;
        if (vpls.vpls[j].type() == VPLType::Surface && !s.bsdfs[vpls.vpls[j].index()]->is_lambertian()) {
          ++glossy;  // the same arithmetic in the same order: bitwise
          EXPECT_TRUE(a.value.r == e.value.r && a.value.g == e.value.g && a.value.b == e.value.b) << j;
          EXPECT_TRUE(a.unbounded.r == e.unbounded.r && a.unbounded.g == e.unbounded.g) << j;
        } else {  // the Lambertian fast path computes G from the unnormalised offset: rounding apart
          for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.value[c], e.value[c], 1e-5f * e.value[c] + 1e-30f) << j;
        }
      }
    }
    EXPECT_GT(glossy, 10000u);
    EXPECT_GT(valid, 50000u);
  }
}

// What reconstruction cuts learn from a sample: clusters and lights the closed box stops are
// in its cut records, occluded (an absent child would let reconstruction count its parent as
// visible everywhere).
TEST(Enclosure, LightcutsRecordsBlockedSkyAsOccludedForReconstruction) {
  const BoxLightcuts f;
  const Scene& s = f.s;
  const LightTree& t = f.lc.tree();
  size_t blocked_records = 0;
  for (const Receiver& r : lightcuts_test::camera_receivers(s)) {
    ShadeCounts counts;
    CutResult res;
    f.lc.shade_cut(s, r, f.vpls, f.kernel, counts, &res, nullptr);
    for (const CutRecord& c : res.cut) {
      if (t.kind(c.node) != LightTreeKind::Directional || !s.enclosure().blocks(r.si.p, t.lo(c.node), t.hi(c.node)))
        continue;
      ++blocked_records;
      EXPECT_EQ(c.visibility, 0) << "node " << c.node;
      EXPECT_TRUE(c.culled) << "node " << c.node << ": not part of the cut";
    }
  }
  EXPECT_GT(blocked_records, 1000u);
}
