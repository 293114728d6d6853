// The Embree wrapper against a brute-force ray/triangle reference on random geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "accel/accel.h"
#include "core/rng.h"
#include "core/sampling.h"
#include "scene/mesh.h"

using namespace ml;

namespace {

// Möller-Trumbore, in double: the ground truth for closest hits.
bool ray_triangle(const Ray& r, const Vec3& a, const Vec3& b, const Vec3& c, double& t_out) {
  double e1[3] = {double(b.x) - a.x, double(b.y) - a.y, double(b.z) - a.z};
  double e2[3] = {double(c.x) - a.x, double(c.y) - a.y, double(c.z) - a.z};
  double d[3] = {r.d.x, r.d.y, r.d.z};
  double p[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]};
  double det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
  if (std::abs(det) < 1e-14) return false;
  double s[3] = {double(r.o.x) - a.x, double(r.o.y) - a.y, double(r.o.z) - a.z};
  double u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) / det;
  if (u < 0 || u > 1) return false;
  double q[3] = {s[1] * e1[2] - s[2] * e1[1], s[2] * e1[0] - s[0] * e1[2], s[0] * e1[1] - s[1] * e1[0]};
  double v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
  if (v < 0 || u + v > 1) return false;
  double t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det;
  if (t <= r.tmin || t >= r.tmax) return false;
  t_out = t;
  return true;
}

// The BVH over scene meshes (Accel sees positions and indices only).
Accel make_accel(const std::vector<TriangleMesh>& meshes) {
  std::vector<AccelMesh> geometry;
  for (const TriangleMesh& m : meshes) geometry.push_back(AccelMesh{m.positions, m.indices});
  return Accel(geometry);
}

std::vector<TriangleMesh> random_meshes(PCG32& rng, int n_meshes, int tris_per_mesh) {
  std::vector<TriangleMesh> meshes(n_meshes);
  for (auto& m : meshes) {
    for (int t = 0; t < tris_per_mesh; ++t) {
      Vec3 c(rng.next_float() * 4 - 2, rng.next_float() * 4 - 2, rng.next_float() * 4 - 2);
      for (int k = 0; k < 3; ++k) {
        m.positions.push_back(c + Vec3(rng.next_float() - 0.5f, rng.next_float() - 0.5f, rng.next_float() - 0.5f) * 0.6f);
        m.indices.push_back(uint32_t(m.positions.size() - 1));
      }
    }
  }
  return meshes;
}

}  // namespace

TEST(Accel, ClosestHitMatchesBruteForce) {
  PCG32 rng(3, 5);
  auto meshes = random_meshes(rng, 3, 60);
  Accel accel = make_accel(meshes);
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    Ray r{Vec3(rng.next_float() * 6 - 3, rng.next_float() * 6 - 3, rng.next_float() * 6 - 3),
          square_to_uniform_sphere(Vec2(rng.next_float(), rng.next_float())), 0.f, kInfinity};
    double best = INFINITY;
    uint32_t best_mesh = ~0u, best_prim = ~0u;
    for (uint32_t m = 0; m < meshes.size(); ++m)
      for (uint32_t t = 0; t < meshes[m].triangle_count(); ++t) {
        double th;
        const auto& P = meshes[m].positions;
        if (ray_triangle(r, P[3 * t], P[3 * t + 1], P[3 * t + 2], th) && th < best) {
          best = th;
          best_mesh = m;
          best_prim = t;
        }
      }
    Hit hit;
    bool got = accel.intersect(r, hit);
    EXPECT_EQ(got, best_mesh != ~0u) << "ray " << i;
    if (got && best_mesh != ~0u) {
      ++hits;
      EXPECT_NEAR(hit.t, best, 1e-3 * (1 + best)) << "ray " << i;
      // Ties between nearly coincident triangles may pick either; require the same t then.
      if (hit.mesh != best_mesh || hit.prim != best_prim) {
        EXPECT_NEAR(hit.t, best, 1e-4 * (1 + best));
      }
      // Barycentrics reconstruct the hit point.
      const auto& P = meshes[hit.mesh].positions;
      Vec3 p = P[3 * hit.prim] * (1 - hit.b1 - hit.b2) + P[3 * hit.prim + 1] * hit.b1 + P[3 * hit.prim + 2] * hit.b2;
      Vec3 q = r.at(hit.t);
      EXPECT_NEAR(length(p - q), 0.f, 1e-3f);
    }
  }
  EXPECT_GT(hits, 100);  // the test would be vacuous if nothing were hit
}

TEST(Accel, OcclusionAndBatchAgree) {
  PCG32 rng(9, 1);
  auto meshes = random_meshes(rng, 2, 80);
  Accel accel = make_accel(meshes);
  std::vector<Ray> rays;
  for (int i = 0; i < 1500; ++i) {
    Vec3 a(rng.next_float() * 6 - 3, rng.next_float() * 6 - 3, rng.next_float() * 6 - 3);
    Vec3 b(rng.next_float() * 6 - 3, rng.next_float() * 6 - 3, rng.next_float() * 6 - 3);
    float d = length(b - a);
    rays.push_back(Ray{a, (b - a) / d, 0.f, d});
  }
  std::vector<uint8_t> batch(rays.size());
  accel.occluded_batch(rays, batch);
  int blocked = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    bool single = accel.occluded(rays[i]);
    Hit h;
    bool any = accel.intersect(rays[i], h);
    EXPECT_EQ(single, any) << i;
    EXPECT_EQ(bool(batch[i]), single) << i;
    blocked += single;
  }
  EXPECT_GT(blocked, 100);
  EXPECT_LT(blocked, 1400);
}

TEST(Accel, RespectsRayInterval) {
  TriangleMesh m;
  m.positions = {Vec3(-1, -1, 2), Vec3(1, -1, 2), Vec3(0, 1, 2)};
  m.indices = {0, 1, 2};
  Accel accel = make_accel({m});
  Ray r{Vec3(0, 0, 0), Vec3(0, 0, 1), 0.f, kInfinity};
  Hit h;
  ASSERT_TRUE(accel.intersect(r, h));
  EXPECT_NEAR(h.t, 2.f, 1e-5f);
  r.tmax = 1.9f;
  EXPECT_FALSE(accel.occluded(r));
  r.tmax = 2.1f;
  EXPECT_TRUE(accel.occluded(r));
  r.tmin = 2.05f;
  EXPECT_FALSE(accel.occluded(r));
}

TEST(Accel, EmptySceneHitsNothing) {
  Accel accel = make_accel({});
  Hit h;
  EXPECT_FALSE(accel.intersect(Ray{Vec3(0, 0, 0), Vec3(0, 0, 1)}, h));
}
