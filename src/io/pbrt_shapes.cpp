// pbrt-v4 shapes -> world-space triangle meshes (pbrt-v4 src/pbrt/shapes.cpp):
//   trianglemesh  P, indices (optional for one triangle), N, uv (pbrt-v3: st, "float uv")
//   plymesh       filename (our PLY reader)
//   bilinearmesh  P, indices (4 per patch: p00 p10 p01 p11), N, uv -> two triangles per patch
//   sphere        radius (full spheres), disk: radius, height (full disks)
// Orientation as pbrt's: the geometric normal follows the winding, turned over by
// ReverseOrientation xor a handedness-swapping transform; with normals N (reversed by
// ReverseOrientation) it is turned to agree with them (pbrt's FaceForward(n, ns)).
#include <cmath>

#include "io/loaders.h"
#include "io/pbrt_build.h"
#include "io/shapes.h"

namespace ml::pbrt {

namespace {

void check_indices(ParamList& p, const Param& at, const std::vector<int>& idx, size_t vertices, size_t group) {
  if (idx.size() % group != 0)
    p.fail_param(at, fmt::format("{} indices is not a multiple of {}", idx.size(), group));
  for (int i : idx)
    if (i < 0 || size_t(i) >= vertices)
      p.fail_param(at, fmt::format("index {} is out of range (the mesh has {} vertices)", i, vertices));
}

// The per-vertex attributes of trianglemesh and bilinearmesh.
TriangleMesh read_vertices(ParamList& p) {
  TriangleMesh m;
  const Param* pp = p.find("P");
  if (!pp) p.fail("a mesh needs vertex positions \"point3 P\"");
  m.positions = p.get_vec3s("P");
  for (const char* n : {"N"}) {
    if (const Param* np = p.find(n)) {
      m.normals = p.get_vec3s(n);
      if (m.normals.size() != m.positions.size())
        p.fail_param(*np, fmt::format("{} normals for {} vertices", m.normals.size(), m.positions.size()));
    }
  }
  for (const char* n : {"uv", "st"}) {
    if (const Param* up = p.find(n)) {
      m.uvs = p.get_vec2s(n);
      if (m.uvs.size() != m.positions.size())
        p.fail_param(*up, fmt::format("{} uvs for {} vertices", m.uvs.size(), m.positions.size()));
      break;
    }
  }
  return m;
}

TriangleMesh triangle_mesh(ParamList& p) {
  TriangleMesh m = read_vertices(p);
  const Param* ip = p.find("indices");
  std::vector<int> idx = p.get_ints("indices");
  if (!ip) {
    if (m.positions.size() != 3) p.fail("\"integer indices\" is required unless the mesh is one triangle");
    idx = {0, 1, 2};
  } else {
    check_indices(p, *ip, idx, m.positions.size(), 3);
  }
  for (int i : idx) m.indices.push_back(uint32_t(i));
  return m;
}

TriangleMesh bilinear_mesh(LoaderContext& ctx, ParamList& p) {
  TriangleMesh m = read_vertices(p);
  const Param* ip = p.find("indices");
  std::vector<int> idx = p.get_ints("indices");
  if (!ip) {
    if (m.positions.size() != 4) p.fail("\"integer indices\" is required unless the mesh is one patch");
    idx = {0, 1, 2, 3};
  } else {
    check_indices(p, *ip, idx, m.positions.size(), 4);
  }
  bool curved = false;
  for (size_t i = 0; i + 3 < idx.size(); i += 4) {
    uint32_t a = uint32_t(idx[i]), b = uint32_t(idx[i + 1]), c = uint32_t(idx[i + 2]), d = uint32_t(idx[i + 3]);
    // p00 p10 p01 p11: the patch's corners in uv order; (p00, p10, p11) and (p00, p11, p01).
    m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
    Vec3 n = cross(m.positions[b] - m.positions[a], m.positions[c] - m.positions[a]);
    float len = length(n);
    if (len > 0.f && std::abs(dot(n / len, m.positions[d] - m.positions[a])) >
                         1e-4f * length(m.positions[d] - m.positions[a]) + 1e-7f)
      curved = true;
  }
  if (curved)
    ctx.warnings().add("{}: {}: curved bilinear patches are approximated by two triangles each", p.loc().str(),
                       p.context());
  return m;
}

void warn_partial(LoaderContext& ctx, ParamList& p, const char* name, float value, float full) {
  if (p.has(name) && p.get_float(name, full) != full)
    ctx.warnings().add("{}: {}: partial shapes ({} {}) are not supported; using the whole shape", p.find(name)->loc.str(),
                       p.context(), name, value);
}

}  // namespace

std::vector<TriangleMesh> build_shape(LoaderContext& ctx, const std::string& type, ParamList& p,
                                      const Transform& world_from_object, bool reverse) {
  TriangleMesh m;
  bool analytic = false;  // normals define the orientation (sphere, disk)
  if (type == "trianglemesh" || type == "loopsubdiv") {
    if (type == "loopsubdiv") {
      p.ignore("levels");
      ctx.warnings().add("{}: {}: subdivision surfaces are not supported; rendering the control mesh", p.loc().str(),
                         p.context());
    }
    m = triangle_mesh(p);
  } else if (type == "bilinearmesh") {
    m = bilinear_mesh(ctx, p);
  } else if (type == "plymesh") {
    const Param* fp = p.find("filename");
    std::string filename = p.get_string("filename", "");
    if (filename.empty()) p.fail("a plymesh needs a filename");
    std::string path = ctx.resolve_file(p, *fp, filename);
    auto it = ctx.ply_files.find(path);
    if (it == ctx.ply_files.end()) {
      TriangleMesh read;
      try {
        read = read_ply_mesh(path, ctx.warnings());
      } catch (const Error& e) {
        p.fail_param(*fp, e.what());
      }
      it = ctx.ply_files.emplace(path, std::move(read)).first;
    }
    m = it->second;
    m.name = filename;
    if (const Param* d = p.find("displacement")) {
      ctx.warnings().add("{}: {}: displacement is not supported; ignored", d->loc.str(), p.context());
      p.ignore("displacement");
      p.ignore("edgelength");
    }
  } else if (type == "sphere") {
    float r = p.get_float("radius", 1.f);
    if (!(r > 0.f)) p.fail(fmt::format("a sphere's radius {} must be positive", r));
    warn_partial(ctx, p, "zmin", p.has("zmin") ? p.get_float("zmin", -r) : -r, -r);
    warn_partial(ctx, p, "zmax", p.has("zmax") ? p.get_float("zmax", r) : r, r);
    warn_partial(ctx, p, "phimax", p.has("phimax") ? p.get_float("phimax", 360.f) : 360.f, 360.f);
    m = make_sphere_mesh();
    transform_mesh(m, Transform::scale(Vec3(r)));
    analytic = true;
  } else if (type == "disk") {
    float r = p.get_float("radius", 1.f), h = p.get_float("height", 0.f);
    if (!(r > 0.f)) p.fail(fmt::format("a disk's radius {} must be positive", r));
    warn_partial(ctx, p, "innerradius", p.has("innerradius") ? p.get_float("innerradius", 0.f) : 0.f, 0.f);
    warn_partial(ctx, p, "phimax", p.has("phimax") ? p.get_float("phimax", 360.f) : 360.f, 360.f);
    m = make_disk_mesh();
    transform_mesh(m, Transform::translate(Vec3(0.f, 0.f, h)) * Transform::scale(Vec3(r, r, 1.f)));
    analytic = true;
  } else {
    ctx.warnings().add("{}: {}: shape type '{}' is not supported; skipped", p.loc().str(), p.context(), type);
    p.ignore_all();
    return {};
  }
  for (const char* n : {"S", "faceIndices"})
    if (const Param* q = p.find(n)) {
      ctx.warnings().add("{}: {}: \"{}\" (tangents / face ids) is not used", q->loc.str(), p.context(), n);
      p.ignore(n);
    }
  for (const char* n : {"alpha", "emissionfilename"})
    if (const Param* q = p.find(n)) {
      ctx.warnings().add("{}: {}: \"{}\" is not supported; ignored", q->loc.str(), p.context(), n);
      p.ignore(n);
    }
  p.report_unused(ctx.warnings());
  if (m.name.empty()) m.name = fmt::format("{} at {}", type, p.loc().str());
  transform_mesh(m, world_from_object);
  if (analytic || !m.normals.empty()) {
    if (reverse)
      for (Vec3& n : m.normals) n = -n;
    orient_faces_to_normals(m);
  } else if (reverse != world_from_object.flips_handedness()) {
    flip_mesh_normals(m);
  }
  if (m.triangle_count() == 0) {
    ctx.warnings().add("{}: {}: the shape has no triangles; skipped", p.loc().str(), p.context());
    return {};
  }
  std::vector<TriangleMesh> out;
  out.push_back(std::move(m));
  return out;
}

}  // namespace ml::pbrt
