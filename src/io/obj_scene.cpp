// A bare Wavefront OBJ + MTL as a complete Scene (load_obj_scene).
//
// Geometry: one TriangleMesh per material (faces grouped by usemtl), object space = world.
// Materials (MTL, with the PBR extension's Pr/Pm as tinyobjloader reads them), tried in order:
//   illum 4/6/7/9          -> dielectric, int_ior = Ni (1.5 when Ni is missing), ext_ior 1,
//                             specular reflectance Ks, transmittance Tf (1 where black). The
//                             derived MTLs of shared/scenes write glass as illum 7 + Ni + Tf.
//   Pm >= 1                -> conductor. The derived MTLs write conductors as Ks = the normal-
//                             incidence Fresnel reflectance F0 of (eta, k), Pr = sqrt(alpha),
//                             Pm 1 (their header comment), so alpha = Pr^2 (GGX); Pr 0 is a
//                             smooth conductor. (eta, k) are recovered from F0 = Ks (Kd when
//                             Ks is black) with Gulbrandsen's (2014) artist-friendly mapping at
//                             edge tint 1: exactly F0 at normal incidence, white at grazing.
//   0 < Pm < 1             -> principled (base colour Kd/map_Kd, metallic Pm, roughness Pr).
//   Pr > 0 (no Pm)         -> rough plastic (the derived MTLs' plastics: Ks 0.04 + Pr): GGX
//                             alpha = Pr^2, int_ior Ni (1.5 when missing), specular
//                             reflectance Ks / F0(int_ior) (clamped to 1), diffuse Kd/map_Kd.
//   Ks > 0                 -> modified Phong (Kd, Ks, exponent Ns).
//   otherwise              -> diffuse Kd/map_Kd.
// All but dielectrics are wrapped in twosided (OBJ has no sidedness; Blender, which rendered
// the references, shades both faces). map_Kd replaces Kd, as Blender's OBJ importer does.
// Ke > 0 makes the mesh a one-sided area light of radiance Ke (emitting on the side of its
// normals / winding, as pbrt and Mitsuba area lights do).
//
// Camera: the "# camera ... position ... target ... up ... fov ..." comment that the derived
// OBJs carry in their leading comment block, else a camera on +z framing the bounding box
// (the scenes are y-up) with a 40 degree horizontal fov. Film 512x512, box filter, 16 spp,
// integrator "path". No emitter -> a constant environment light of radiance 1. Each default
// used is reported in Scene::warnings.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "core/image.h"
#include "io/loaders.h"
#include "io/shapes.h"
#include "io/obj_common.h"
#include "scene/bsdfs.h"
#include "scene/lights.h"
#include "scene/texture.h"

namespace ml {
namespace {

constexpr int kDefaultFilm = 512;
constexpr float kDefaultFovDeg = 40.f;

std::string dir_of(const std::string& path) {
  size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

struct CameraComment {
  size_t line = 0;
  Vec3 position, target, up;
  float fov = 0;
  FovAxis axis = FovAxis::X;
  int width = 0, height = 0;  // 0: not given
};

// Reads the OBJ's leading comment block for the camera line the derived OBJs carry, e.g.
//   # camera (from scene-v4.pbrt): position 0 1 6.8  target 0 1 5.8  up 0 1 0  fov 19.5 deg (pbrt: shorter image axis)
// optionally with "image WxH". A camera line that does not parse is reported and ignored.
std::optional<CameraComment> read_camera_comment(const std::string& path, Warnings& warnings) {
  std::ifstream in(path);
  std::string line;
  for (size_t line_no = 1; std::getline(in, line); ++line_no) {
    size_t b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos) continue;
    if (line[b] != '#') break;  // the comment block is over
    if (line.find("camera") == std::string::npos || line.find("position") == std::string::npos) continue;
    std::istringstream ss(line.substr(b + 1));
    CameraComment c;
    c.line = line_no;
    bool pos = false, tgt = false, up = false, fov = false;
    for (std::string w; ss >> w;) {
      const auto vec = [&](Vec3& v) { return bool(ss >> v.x >> v.y >> v.z); };
      if (w == "position") pos = vec(c.position);
      else if (w == "target") tgt = vec(c.target);
      else if (w == "up") up = vec(c.up);
      else if (w == "fov") fov = bool(ss >> c.fov);
      else if (w == "image" || w == "film") {
        std::string wh;
        if (ss >> wh && std::sscanf(wh.c_str(), "%dx%d", &c.width, &c.height) != 2) c.width = c.height = 0;
      }
    }
    if (line.find("shorter") != std::string::npos) c.axis = FovAxis::Smaller;
    else if (line.find("vertical") != std::string::npos) c.axis = FovAxis::Y;
    else if (line.find("diagonal") != std::string::npos) c.axis = FovAxis::Diagonal;
    const Vec3 dir = c.target - c.position;
    const bool sane = pos && tgt && up && fov && c.fov > 0 && c.fov < 180 && is_finite(c.position) && is_finite(c.target) &&
                      length(dir) > 0 && length(cross(c.up, dir)) > 1e-6f * length(dir) * length(c.up) &&
                      (c.width == 0 || (c.width > 0 && c.height > 0 && c.width <= 1 << 16 && c.height <= 1 << 16));
    if (!sane) {
      warnings.add("OBJ '{}': line {}: camera comment not understood (needs position, target, up, fov in (0,180)); "
                   "framing the scene instead", path, line_no);
      return std::nullopt;
    }
    return c;
  }
  return std::nullopt;
}

// Gulbrandsen, "Artist Friendly Metallic Fresnel", JCGT 3(4), 2014, with edge tint g = 1:
// n = (1-r)/(1+r), k = sqrt((r (n+1)^2 - (n-1)^2) / (1-r)) gives F(0) = r exactly.
void f0_to_eta_k(RGB f0, RGB* eta, RGB* k) {
  for (int c = 0; c < 3; ++c) {
    const float r = std::clamp(f0[c], 0.f, 0.999f);
    const float n = (1.f - r) / (1.f + r);
    (*eta)[c] = n;
    (*k)[c] = std::sqrt(std::max(0.f, (r * (n + 1.f) * (n + 1.f) - (n - 1.f) * (n - 1.f)) / (1.f - r)));
  }
}

RGB rgb(const tinyobj::real_t* v) { return RGB(float(v[0]), float(v[1]), float(v[2])); }

class TextureCache {
 public:
  TextureCache(std::string obj_path, Warnings& warnings) : obj_path_(std::move(obj_path)), warnings_(warnings) {}
  // Null when the file cannot be read (reported once per file; the caller substitutes 0.5).
  TextureRef get(const std::string& name, const std::string& material) {
    std::string rel = name;
    for (char& ch : rel)
      if (ch == '\\') ch = '/';  // MTLs written on Windows
    const std::string full = (!rel.empty() && rel[0] == '/') ? rel : dir_of(obj_path_) + rel;
    auto it = cache_.find(full);
    if (it != cache_.end()) return it->second;
    TextureRef tex;
    try {
      Image img = read_image(full);
      tex = std::make_shared<BitmapTexture>(full, img.width, img.height, std::move(img.pixels),
                                            BitmapTexture::Filter::Bilinear, Transform());
    } catch (const Error& e) {
      warnings_.add("OBJ '{}': material '{}': texture '{}' not loaded ({}); reflectance 0.5 used instead", obj_path_,
                    material, full, e.what());
    }
    cache_[full] = tex;
    return tex;
  }

 private:
  std::string obj_path_;
  Warnings& warnings_;
  std::map<std::string, TextureRef> cache_;
};

struct Material {
  BSDFRef bsdf;
  RGB emission;
};

Material make_material(const tinyobj::material_t& m, const std::string& path, TextureCache& textures, Warnings& warnings) {
  const std::string& name = m.name;
  const RGB kd = rgb(m.diffuse), ks = rgb(m.specular), tf = rgb(m.transmittance);
  TextureRef kd_tex;
  if (!m.diffuse_texname.empty()) {
    kd_tex = textures.get(m.diffuse_texname, name);
    const tinyobj::texture_option_t& o = m.diffuse_texopt;
    if (kd_tex && (o.scale[0] != 1 || o.scale[1] != 1 || o.origin_offset[0] != 0 || o.origin_offset[1] != 0))
      warnings.add("OBJ '{}': material '{}': map_Kd options -s/-o ignored (uv used as is)", path, name);
    if (!kd_tex) kd_tex = constant_texture(RGB(0.5f));  // the default material's reflectance
  }
  if (!kd_tex) kd_tex = constant_texture(kd);
  const auto unsupported = [&](const std::string& tex, const char* what) {
    if (!tex.empty()) warnings.add("OBJ '{}': material '{}': {} '{}' not supported, ignored", path, name, what, tex);
  };
  unsupported(m.specular_texname, "map_Ks");
  unsupported(m.specular_highlight_texname, "map_Ns");
  unsupported(m.bump_texname, "bump map");
  unsupported(m.normal_texname, "normal map");
  unsupported(m.displacement_texname, "displacement map");
  unsupported(m.alpha_texname, "map_d (alpha)");
  unsupported(m.roughness_texname, "map_Pr");
  unsupported(m.metallic_texname, "map_Pm");
  unsupported(m.emissive_texname, "map_Ke (Ke used)");

  Material out;
  out.emission = rgb(m.emission);
  const float ior = float(m.ior) != 1.f ? float(m.ior) : 1.5f;
  const float pr = float(m.roughness), pm = float(m.metallic);
  std::string used;
  const int illum = m.illum;
  if (illum == 4 || illum == 6 || illum == 7 || illum == 9) {
    if (float(m.ior) == 1.f)
      warnings.add("OBJ '{}': material '{}': glass (illum {}) without Ni; index of refraction 1.5 used", path, name, illum);
    out.bsdf = make_dielectric(ior, 1.f, constant_texture(ks.is_black() ? RGB(1.f) : ks),
                               constant_texture(tf.is_black() ? RGB(1.f) : tf));
    used = "a dielectric (glass)";
  } else if (pm >= 0.999f) {
    RGB eta, k;
    f0_to_eta_k(ks.is_black() ? kd : ks, &eta, &k);
    const float alpha = pr * pr;
    BSDFRef inner = alpha > 0.f ? make_rough_conductor(MicrofacetType::GGX, alpha, alpha, eta, k, constant_texture(RGB(1.f)))
                                : make_conductor(eta, k, constant_texture(RGB(1.f)));
    out.bsdf = make_twosided(inner);
    used = "a conductor";
  } else if (pm > 0.f) {
    out.bsdf = make_twosided(make_principled(kd_tex, pm, pr, 0.5f));
    used = "a principled BSDF";
  } else if (pr > 0.f) {
    const float f0 = ((ior - 1.f) / (ior + 1.f)) * ((ior - 1.f) / (ior + 1.f));
    const RGB spec = clamp(ks / f0, 0.f, 1.f);
    out.bsdf = make_twosided(make_rough_plastic(MicrofacetType::GGX, pr * pr, ior, 1.f, kd_tex, constant_texture(spec), false));
    used = "a rough plastic";
  } else if (ks.max_component() > 0.f) {
    out.bsdf = make_twosided(make_phong(kd_tex, constant_texture(ks), std::max(0.f, float(m.shininess))));
    used = "a Phong BSDF";
    // As Mitsuba 0.6's phong does: report, do not rescale (the file's colours are kept).
    if ((kd_tex->max_value() + ks).max_component() > 1.f)
      warnings.add("OBJ '{}': material '{}': Kd + Ks exceeds 1; the Phong BSDF does not conserve energy", path, name);
  } else {
    out.bsdf = make_twosided(make_diffuse(kd_tex));
    used = "a diffuse BSDF";
  }
  if (m.dissolve < 1)
    warnings.add("OBJ '{}': material '{}': d = {} (transparency) is not supported; rendered opaque as {}", path, name,
                 m.dissolve, used);
  return out;
}

void frame_scene(Scene& scene, const AABB& box, const std::string& path) {
  const Vec3 eye = frame_box(scene.camera, box, scene.film.width, scene.film.height, kDefaultFovDeg);
  scene.warnings.add("OBJ '{}': no camera comment; default camera at {} looking along -z at the bounding-box centre {}, "
                     "fov {} deg horizontal", path, to_string(eye), to_string(box.center()), kDefaultFovDeg);
}

}  // namespace

Scene load_obj_scene(const std::string& path) {
  Scene scene;
  scene.source = path;
  tinyobj::ObjReader reader;
  obj::parse(path, /*with_materials=*/true, reader, scene.warnings);
  const std::vector<tinyobj::material_t>& mats = reader.GetMaterials();

  // Material ids in the order the faces first use them.
  std::vector<int> order;
  std::set<int> seen;
  size_t no_material_faces = 0;
  for (const tinyobj::shape_t& s : reader.GetShapes())
    for (size_t f = 0; f < s.mesh.material_ids.size(); ++f) {
      int id = s.mesh.material_ids[f];
      if (id < -1 || id >= int(mats.size())) id = -1;
      if (id == -1) ++no_material_faces;
      if (seen.insert(id).second) order.push_back(id);
    }

  TextureCache textures(path, scene.warnings);
  AABB box;
  for (int id : order) {
    const std::string mat_name = id >= 0 ? mats[size_t(id)].name : std::string("default");
    TriangleMesh mesh = obj::build_mesh(reader, fmt::format("{}[{}]", path, mat_name), id, scene.warnings);
    if (mesh.triangle_count() == 0) continue;
    Material mat;
    if (id >= 0) {
      mat = make_material(mats[size_t(id)], path, textures, scene.warnings);
    } else {
      mat.bsdf = make_twosided(make_diffuse(constant_texture(RGB(0.5f))));
      scene.warnings.add("OBJ '{}': {} faces have no material (no usemtl, or a name not in the .mtl): default diffuse "
                         "0.5 used", path, no_material_faces);
    }
    mesh.bsdf = int(scene.bsdfs.size());
    scene.bsdfs.push_back(mat.bsdf);
    if (mat.emission.max_component() > 0.f) {
      // The light keeps its own copy of the triangles: drop degenerate ones first so that the
      // light and the mesh Scene::build() leaves agree triangle for triangle.
      if (size_t dropped = mesh.remove_degenerate_triangles())
        scene.warnings.add("OBJ '{}': emitter '{}': {} degenerate triangles dropped", path, mat_name, dropped);
      if (mesh.triangle_count() == 0) continue;
      mesh.light = int(scene.lights.size());
      scene.lights.push_back(make_area_light(mesh, mat.emission));
    }
    box.expand(mesh.bounds());
    scene.meshes.push_back(std::move(mesh));
  }
  if (scene.meshes.empty()) fail("OBJ '{}': no triangles (no face with 3 or more corners)", path);

  scene.film = FilmDesc{};
  scene.film.width = scene.film.height = kDefaultFilm;
  scene.film.filter = FilterKind::Box;
  scene.film.filter_radius = 0.5f;
  scene.spp = 16;
  scene.integrator = IntegratorDesc{};
  scene.integrator.type = "path";

  if (std::optional<CameraComment> c = read_camera_comment(path, scene.warnings)) {
    if (c->width > 0) {
      scene.film.width = c->width;
      scene.film.height = c->height;
    }
    Camera& cam = scene.camera;
    cam.world_from_camera = Transform::lookat(c->position, c->target, c->up);
    cam.fov_deg = c->fov;
    cam.fov_axis = c->axis;
    cam.far_clip = std::max(cam.far_clip, 4.f * (length(box.center() - c->position) + length(box.extent())));
    scene.warnings.add("OBJ '{}': camera from the comment on line {}: position {}, target {}, fov {} deg{}", path, c->line,
                       to_string(c->position), to_string(c->target), c->fov,
                       c->axis == FovAxis::Smaller ? " (shorter image axis)" : "");
  } else {
    frame_scene(scene, box, path);
  }
  scene.camera.width = scene.film.width;
  scene.camera.height = scene.film.height;
  scene.camera.update();

  if (scene.lights.empty()) {
    scene.lights.push_back(make_constant_light(RGB(1.f)));
    scene.warnings.add("OBJ '{}': nothing emits (no material with Ke > 0): added a default constant environment light "
                       "of radiance 1", path);
  }
  return scene;
}

}  // namespace ml
