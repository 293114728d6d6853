// Mitsuba 3's built-in shapes as triangle meshes (see shapes.h).
#include "io/shapes.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/error.h"

namespace ml {

namespace {

constexpr double kPiD = 3.14159265358979323846;

// Our uv from Mitsuba's (v = 0 at the top of an image there, at the bottom here).
Vec2 uv_from_mitsuba(float u, float v) { return Vec2(u, 1.f - v); }

// Angle between two unit vectors, in the numerically stable form Mitsuba uses (unit_angle).
float unit_angle(const Vec3& a, const Vec3& b) {
  if (dot(a, b) < 0.f) return kPi - 2.f * std::asin(std::min(1.f, length(a + b) * 0.5f));
  return 2.f * std::asin(std::min(1.f, length(b - a) * 0.5f));
}

void add_triangle(TriangleMesh& m, uint32_t a, uint32_t b, uint32_t c) {
  m.indices.push_back(a);
  m.indices.push_back(b);
  m.indices.push_back(c);
}

}  // namespace

TriangleMesh make_rectangle_mesh() {
  TriangleMesh m;
  m.name = "rectangle";
  const float xy[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  for (const auto& p : xy) {
    m.positions.emplace_back(p[0], p[1], 0.f);
    m.normals.emplace_back(0.f, 0.f, 1.f);
    m.uvs.push_back(uv_from_mitsuba(0.5f * (p[0] + 1.f), 0.5f * (p[1] + 1.f)));
  }
  add_triangle(m, 0, 1, 2);
  add_triangle(m, 0, 2, 3);
  return m;
}

TriangleMesh make_disk_mesh(int segments) {
  if (segments < 3) fail("disk: {} segments, need at least 3", segments);
  TriangleMesh m;
  m.name = "disk";
  const uint32_t n = uint32_t(segments);
  // One centre vertex per segment, so that the centre's uv (r = 0) can carry that segment's
  // phi; the rim has n + 1 vertices, the last repeating the first with phi = 2 pi (v = 1).
  for (uint32_t i = 0; i < n; ++i) {
    m.positions.emplace_back(0.f, 0.f, 0.f);
    m.normals.emplace_back(0.f, 0.f, 1.f);
    m.uvs.push_back(uv_from_mitsuba(0.f, (float(i) + 0.5f) / float(n)));
  }
  for (uint32_t i = 0; i <= n; ++i) {
    double phi = 2.0 * kPiD * double(i % n) / double(n);
    m.positions.emplace_back(float(std::cos(phi)), float(std::sin(phi)), 0.f);
    m.normals.emplace_back(0.f, 0.f, 1.f);
    m.uvs.push_back(uv_from_mitsuba(1.f, float(i) / float(n)));
  }
  for (uint32_t i = 0; i < n; ++i) add_triangle(m, i, n + i, n + i + 1);
  return m;
}

TriangleMesh make_cube_mesh() {
  // The vertex, normal, uv and face tables of mitsuba3 src/shapes/cube.cpp.
  static const float v[24][3] = {{1, -1, -1}, {1, -1, 1},  {-1, -1, 1}, {-1, -1, -1}, {1, 1, -1},  {-1, 1, -1},
                                 {-1, 1, 1},  {1, 1, 1},   {1, -1, -1}, {1, 1, -1},   {1, 1, 1},   {1, -1, 1},
                                 {1, -1, 1},  {1, 1, 1},   {-1, 1, 1},  {-1, -1, 1},  {-1, -1, 1}, {-1, 1, 1},
                                 {-1, 1, -1}, {-1, -1, -1}, {1, 1, -1}, {1, -1, -1},  {-1, -1, -1}, {-1, 1, -1}};
  static const float n[6][3] = {{0, -1, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, {-1, 0, 0}, {0, 0, -1}};
  static const float uv[4][2] = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
  TriangleMesh m;
  m.name = "cube";
  for (int i = 0; i < 24; ++i) {
    m.positions.emplace_back(v[i][0], v[i][1], v[i][2]);
    const float* ni = n[i / 4];
    m.normals.emplace_back(ni[0], ni[1], ni[2]);
    m.uvs.push_back(uv_from_mitsuba(uv[i % 4][0], uv[i % 4][1]));
  }
  for (uint32_t f = 0; f < 6; ++f) {
    uint32_t b = 4 * f;
    add_triangle(m, b, b + 1, b + 2);
    add_triangle(m, b + 3, b, b + 2);
  }
  return m;
}

TriangleMesh make_sphere_mesh(int segments, int rings) {
  if (segments < 3 || rings < 2) fail("sphere: {} x {} tessellation, need at least 3 x 2", segments, rings);
  TriangleMesh m;
  m.name = "sphere";
  const uint32_t ns = uint32_t(segments), nr = uint32_t(rings);
  auto add_vertex = [&](double theta, double phi, float u) {
    Vec3 p(float(std::sin(theta) * std::cos(phi)), float(std::sin(theta) * std::sin(phi)), float(std::cos(theta)));
    m.positions.push_back(p);
    m.normals.push_back(p);
    m.uvs.push_back(uv_from_mitsuba(u, float(theta / kPiD)));
  };
  // Poles get one vertex per segment (their u is that segment's middle); the rows in between
  // have ns + 1 vertices, the last on the seam at u = 1.
  for (uint32_t i = 0; i < ns; ++i) add_vertex(0.0, 2.0 * kPiD * (i + 0.5) / ns, (float(i) + 0.5f) / float(ns));
  const uint32_t row0 = ns;
  for (uint32_t j = 1; j < nr; ++j)
    for (uint32_t i = 0; i <= ns; ++i) add_vertex(kPiD * j / nr, 2.0 * kPiD * (i % ns) / ns, float(i) / float(ns));
  const uint32_t south = uint32_t(m.positions.size());
  for (uint32_t i = 0; i < ns; ++i) add_vertex(kPiD, 2.0 * kPiD * (i + 0.5) / ns, (float(i) + 0.5f) / float(ns));
  auto row = [&](uint32_t j, uint32_t i) { return row0 + (j - 1) * (ns + 1) + i; };
  // Counter-clockwise seen from outside: phi grows counter-clockwise about +z, theta downwards.
  for (uint32_t i = 0; i < ns; ++i) add_triangle(m, i, row(1, i), row(1, i + 1));
  for (uint32_t j = 1; j + 1 < nr; ++j)
    for (uint32_t i = 0; i < ns; ++i) {
      add_triangle(m, row(j, i), row(j + 1, i), row(j + 1, i + 1));
      add_triangle(m, row(j, i), row(j + 1, i + 1), row(j, i + 1));
    }
  for (uint32_t i = 0; i < ns; ++i) add_triangle(m, row(nr - 1, i), south + i, row(nr - 1, i + 1));
  return m;
}

void transform_mesh(TriangleMesh& mesh, const Transform& t) {
  if (t.is_identity()) return;
  for (Vec3& p : mesh.positions) p = t.point(p);
  for (Vec3& n : mesh.normals) {
    Vec3 tn = t.normal(n);
    float len = length(tn);
    if (len > 0.f && std::isfinite(len)) n = tn / len;
  }
}

void compute_vertex_normals(TriangleMesh& mesh) {
  std::vector<Vec3> acc(mesh.positions.size(), Vec3(0.f));
  for (size_t f = 0; f < mesh.triangle_count(); ++f) {
    const uint32_t* idx = &mesh.indices[3 * f];
    const Vec3 v[3] = {mesh.positions[idx[0]], mesh.positions[idx[1]], mesh.positions[idx[2]]};
    Vec3 n = cross(v[1] - v[0], v[2] - v[0]);
    float len2 = length_squared(n);
    if (!(len2 > 0.f) || !std::isfinite(len2)) continue;
    n = n / std::sqrt(len2);
    for (int k = 0; k < 3; ++k) {
      Vec3 a = v[(k + 1) % 3] - v[k], b = v[(k + 2) % 3] - v[k];
      float la = length(a), lb = length(b);
      if (!(la > 0.f) || !(lb > 0.f)) continue;
      acc[idx[k]] += n * unit_angle(a / la, b / lb);
    }
  }
  mesh.normals.resize(acc.size());
  for (size_t i = 0; i < acc.size(); ++i) {
    float len = length(acc[i]);
    mesh.normals[i] = (len > 0.f && std::isfinite(len)) ? acc[i] / len : Vec3(1.f, 0.f, 0.f);
  }
}

void flip_mesh_normals(TriangleMesh& mesh) {
  for (size_t f = 0; f < mesh.triangle_count(); ++f) std::swap(mesh.indices[3 * f + 1], mesh.indices[3 * f + 2]);
  for (Vec3& n : mesh.normals) n = -n;
}

void orient_faces_to_normals(TriangleMesh& mesh) {
  if (mesh.normals.empty()) return;
  for (size_t f = 0; f < mesh.triangle_count(); ++f) {
    uint32_t* idx = &mesh.indices[3 * f];
    Vec3 ns = mesh.normals[idx[0]] + mesh.normals[idx[1]] + mesh.normals[idx[2]];
    if (dot(mesh.face_normal(f), ns) < 0.f) std::swap(idx[1], idx[2]);
  }
}

Vec3 frame_box(Camera& cam, const AABB& box, int width, int height, float fov_deg) {
  const Vec3 c = box.center(), e = box.extent();
  const float aspect = float(width) / float(height);
  const float tan_x = std::tan(0.5f * fov_deg * kPi / 180.f), tan_y = tan_x / aspect;
  // The face of the box nearest the camera (z = hi.z) subtends the widest angle: fit it, with a
  // 5% margin.
  float dist = 1.05f * std::max(0.5f * e.x / tan_x, 0.5f * e.y / tan_y);
  const float diag = std::max(length(e), 1e-6f);
  dist = std::max(dist, 1e-3f * diag) + 0.5f * e.z;
  const Vec3 eye = c + Vec3(0.f, 0.f, dist);
  cam.world_from_camera = Transform::lookat(eye, c, Vec3(0.f, 1.f, 0.f));
  cam.fov_deg = fov_deg;
  cam.fov_axis = FovAxis::X;
  cam.near_clip = std::min(1e-2f, 1e-3f * dist);
  cam.far_clip = std::max(1e4f, 4.f * (dist + diag));
  return eye;
}

}  // namespace ml
