// glTF 2.0 scenes (.gltf, .glb) -> Scene, parsed by Debian's tinygltf (glTF 2.0 spec §3):
//   - the default scene's node hierarchy (matrix, or translation x rotation x scale); a
//     handedness-swapping node transform reverses the winding, as the spec says;
//   - meshes: triangle primitives (strips and fans are unrolled; points and lines skipped with
//     a warning), POSITION, NORMAL, TEXCOORD_0 (v flipped into our convention, v = 0 at the
//     bottom of an image), indices;
//   - materials: pbrMetallicRoughness -> `principled` (diffuse when neither metal nor specular:
//     glTF's BRDF is Lambertian there) (base colour factor and an external base
//     colour texture, metallic and roughness factors; KHR_materials_ior / KHR_materials_specular
//     set its specular), doubleSided -> twosided; emissiveFactor (x KHR_materials_emissive_strength)
//     -> an area light on the primitive; what is not represented is warned;
//   - KHR_lights_punctual point, spot and directional lights (intensity taken as W/sr, W/m^2:
//     no 683 lm/W), cone angles as Mitsuba's spot;
//   - the first perspective camera of the node hierarchy (glTF cameras look along -z with +x to
//     the right: ours look along +z with +x to the left, a half turn about y); none: a default
//     camera framing the scene, as for OBJ.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "core/file_read.h"
#include "core/image.h"
#include "io/gltf_accessors.h"
#include "io/loaders.h"
#include "io/shapes.h"
#include "scene/bsdfs.h"
#include "scene/lights.h"

namespace ml {

namespace {

constexpr int kMaxNodeDepth = 256;
constexpr int kDefaultFilmWidth = 640;

bool read_file_cb(std::vector<unsigned char>* out, std::string* err, const std::string& path, void*) {
  try {
    std::string bytes = read_regular_file(path, kMaxBinaryBytes, "glTF buffer");
    out->assign(bytes.begin(), bytes.end());
    return true;
  } catch (const Error& e) {
    *err = e.what();
    return false;
  }
}
bool file_exists_cb(const std::string& path, void*) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}
std::string expand_path_cb(const std::string& path, void*) { return path; }
bool write_file_cb(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  *err = "writing is not used";
  return false;
}
// Images are not decoded by tinygltf (see gltf_tinygltf.cpp).
bool keep_image_undecoded(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
                          void*) {
  return true;
}

Transform node_transform(const tinygltf::Node& n, const std::string& file) {
  for (const std::vector<double>* v : {&n.matrix, &n.translation, &n.rotation, &n.scale})
    for (double x : *v)
      if (!std::isfinite(x) || std::abs(x) > 3.4e38) fail("{}: node '{}': a transform value is not a finite float", file, n.name);
  if (!n.matrix.empty()) {
    if (n.matrix.size() != 16) fail("{}: node '{}': a matrix needs 16 numbers", file, n.name);
    Mat4 m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m(r, c) = n.matrix[size_t(c * 4 + r)];  // column-major
    try {
      return Transform(m);
    } catch (const Error& e) {
      fail("{}: node '{}': {}", file, n.name, e.what());
    }
  }
  Transform t;
  if (n.translation.size() == 3)
    t = Transform::translate(Vec3(float(n.translation[0]), float(n.translation[1]), float(n.translation[2])));
  if (n.rotation.size() == 4) {
    double x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
    double len = std::sqrt(x * x + y * y + z * z + w * w);
    if (!(len > 0)) fail("{}: node '{}': the rotation quaternion is zero", file, n.name);
    x /= len, y /= len, z /= len, w /= len;
    Mat4 r;
    r(0, 0) = 1 - 2 * (y * y + z * z), r(0, 1) = 2 * (x * y - z * w), r(0, 2) = 2 * (x * z + y * w);
    r(1, 0) = 2 * (x * y + z * w), r(1, 1) = 1 - 2 * (x * x + z * z), r(1, 2) = 2 * (y * z - x * w);
    r(2, 0) = 2 * (x * z - y * w), r(2, 1) = 2 * (y * z + x * w), r(2, 2) = 1 - 2 * (x * x + y * y);
    t = t * Transform(r);
  }
  if (n.scale.size() == 3) {
    Vec3 s(float(n.scale[0]), float(n.scale[1]), float(n.scale[2]));
    if (s.x == 0.f || s.y == 0.f || s.z == 0.f) fail("{}: node '{}': a scale of zero", file, n.name);
    t = t * Transform::scale(s);
  }
  return t;
}

// glTF's camera and light frames look along -z with +x right; ours along +z with +x left.
Transform half_turn_about_y() { return Transform::scale(Vec3(-1.f, 1.f, -1.f)); }

double number(const tinygltf::Value& v, const char* key, double def) {
  if (!v.IsObject() || !v.Has(key)) return def;
  const tinygltf::Value& x = v.Get(key);
  return x.IsNumber() || x.IsInt() ? x.GetNumberAsDouble() : def;
}

class GltfBuilder {
 public:
  GltfBuilder(Scene& scene, const tinygltf::Model& model, const std::string& file)
      : scene_(scene), m_(model), file_(file), dir_(std::filesystem::path(file).parent_path()) {}

  void build() {
    std::vector<int> roots;
    if (!m_.scenes.empty()) {
      int s = m_.defaultScene >= 0 ? m_.defaultScene : 0;
      if (size_t(s) >= m_.scenes.size()) fail("{}: the default scene {} does not exist", file_, s);
      roots = m_.scenes[size_t(s)].nodes;
      if (m_.scenes.size() > 1) warn("the file has {} scenes; rendering scene {}", m_.scenes.size(), s);
    } else {  // no scene: every node that is no other's child
      std::set<int> children;
      for (const tinygltf::Node& n : m_.nodes)
        for (int c : n.children) children.insert(c);
      for (int i = 0; i < int(m_.nodes.size()); ++i)
        if (!children.count(i)) roots.push_back(i);
    }
    std::vector<int> path;
    for (int r : roots) node(r, Transform(), path);
    if (!have_camera_) default_camera();
    scene_.camera.width = scene_.film.width;
    scene_.camera.height = scene_.film.height;
  }

 private:
  template <typename... Args>
  void warn(fmt::format_string<Args...> f, Args&&... args) {
    scene_.warnings.add("{}: {}", file_, fmt::format(f, std::forward<Args>(args)...));
  }

  void node(int index, const Transform& parent, std::vector<int>& path) {
    if (index < 0 || size_t(index) >= m_.nodes.size()) fail("{}: node {} does not exist", file_, index);
    for (int p : path)
      if (p == index) fail("{}: node {} is its own ancestor (the hierarchy has a cycle)", file_, index);
    if (int(path.size()) >= kMaxNodeDepth) fail("{}: nodes nested more than {} deep", file_, kMaxNodeDepth);
    const tinygltf::Node& n = m_.nodes[size_t(index)];
    Transform world = parent * node_transform(n, file_);
    if (n.mesh >= 0) mesh(n.mesh, world, index);
    if (n.camera >= 0) camera(n.camera, world);
    if (n.skin >= 0) warn("node {}: skins are not supported; the mesh is rendered in its bind pose", index);
    auto it = n.extensions.find("KHR_lights_punctual");
    if (it != n.extensions.end()) light(int(number(it->second, "light", -1)), world, index);
    path.push_back(index);
    for (int c : n.children) node(c, world, path);
    path.pop_back();
  }

  // ---- meshes and materials ------------------------------------------------------------------
  void mesh(int index, const Transform& world, int node_index) {
    if (size_t(index) >= m_.meshes.size()) fail("{}: node {}: mesh {} does not exist", file_, node_index, index);
    const tinygltf::Mesh& me = m_.meshes[size_t(index)];
    for (size_t pi = 0; pi < me.primitives.size(); ++pi) {
      const tinygltf::Primitive& p = me.primitives[pi];
      std::string label = fmt::format("mesh {} ('{}') primitive {}", index, me.name, pi);
      int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
      if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        warn("{}: mode {} (points or lines) is not rendered; skipped", label, mode);
        continue;
      }
      if (!p.targets.empty()) warn("{}: morph targets are not supported; the base shape is rendered", label);
      auto attr = [&](const char* name) {
        auto it = p.attributes.find(name);
        return it == p.attributes.end() ? -1 : it->second;
      };
      if (attr("POSITION") < 0) fail("{}: {}: no POSITION attribute", file_, label);
      TriangleMesh tm;
      tm.name = label;
      tm.positions = gltf::read_vec3(m_, attr("POSITION"), file_, "POSITION");
      if (attr("NORMAL") >= 0) {
        tm.normals = gltf::read_vec3(m_, attr("NORMAL"), file_, "NORMAL");
        if (tm.normals.size() != tm.positions.size()) fail("{}: {}: NORMAL and POSITION counts differ", file_, label);
      }
      if (attr("TEXCOORD_0") >= 0) {
        tm.uvs = gltf::read_vec2(m_, attr("TEXCOORD_0"), file_, "TEXCOORD_0");
        if (tm.uvs.size() != tm.positions.size()) fail("{}: {}: TEXCOORD_0 and POSITION counts differ", file_, label);
        for (Vec2& uv : tm.uvs) uv.y = 1.f - uv.y;  // glTF's v runs down the image
      }
      std::vector<uint32_t> idx;
      if (p.indices >= 0) {
        idx = gltf::read_indices(m_, p.indices, tm.positions.size(), file_);
      } else {
        idx.resize(tm.positions.size());
        for (size_t i = 0; i < idx.size(); ++i) idx[i] = uint32_t(i);
      }
      triangulate(mode, idx, tm.indices);
      if (tm.indices.empty()) {
        warn("{}: no triangles; skipped", label);
        continue;
      }
      transform_mesh(tm, world);
      if (world.flips_handedness())  // the spec: a negative determinant reverses the winding
        for (size_t t = 0; t + 2 < tm.indices.size(); t += 3) std::swap(tm.indices[t + 1], tm.indices[t + 2]);
      tm.bsdf = material(p.material);
      emission(p.material, tm, label);
      scene_.meshes.push_back(std::move(tm));
    }
  }

  static void triangulate(int mode, const std::vector<uint32_t>& idx, std::vector<uint32_t>& out) {
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      out.assign(idx.begin(), idx.begin() + long(idx.size() / 3 * 3));
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (size_t i = 2; i < idx.size(); ++i) {
        if (i % 2 == 0) out.insert(out.end(), {idx[i - 2], idx[i - 1], idx[i]});
        else out.insert(out.end(), {idx[i - 1], idx[i - 2], idx[i]});
      }
    } else {
      for (size_t i = 2; i < idx.size(); ++i) out.insert(out.end(), {idx[0], idx[i - 1], idx[i]});
    }
  }

  int material(int index) {
    auto it = materials_.find(index);
    if (it != materials_.end()) return it->second;
    BSDFRef b;
    if (index < 0) {
      b = make_principled(constant_texture(RGB(1.f)), 1.f, 1.f, 0.5f);  // the spec's default material
    } else {
      if (size_t(index) >= m_.materials.size()) fail("{}: material {} does not exist", file_, index);
      b = build_material(m_.materials[size_t(index)], index);
    }
    scene_.bsdfs.push_back(std::move(b));
    return materials_[index] = int(scene_.bsdfs.size()) - 1;
  }

  BSDFRef build_material(const tinygltf::Material& mat, int index) {
    std::string label = fmt::format("material {} ('{}')", index, mat.name);
    const tinygltf::PbrMetallicRoughness& pbr = mat.pbrMetallicRoughness;
    RGB factor(1.f);
    if (pbr.baseColorFactor.size() >= 3)
      factor = RGB(float(pbr.baseColorFactor[0]), float(pbr.baseColorFactor[1]), float(pbr.baseColorFactor[2]));
    float metallic = float(pbr.metallicFactor), roughness = float(pbr.roughnessFactor);
    if (!(metallic >= 0.f && metallic <= 1.f && roughness >= 0.f && roughness <= 1.f) || factor.has_negative())
      fail("{}: {}: factors must lie in [0, 1]", file_, label);
    TextureRef base = constant_texture(factor);
    if (pbr.baseColorTexture.index >= 0) base = base_texture(pbr.baseColorTexture, factor, label);
    if (pbr.metallicRoughnessTexture.index >= 0)
      warn("{}: the metallic-roughness texture is not supported; using the factors", label);
    if (mat.normalTexture.index >= 0) warn("{}: normal maps are not supported; ignored", label);
    if (mat.occlusionTexture.index >= 0) warn("{}: the occlusion texture is not used (a path tracer needs none)", label);
    if (mat.emissiveTexture.index >= 0) warn("{}: the emissive texture is not supported; emitting emissiveFactor", label);
    if (mat.alphaMode != "OPAQUE") warn("{}: alphaMode {} is not supported; rendered opaque", label, mat.alphaMode);
    float specular = 0.5f;  // F0 = 0.04: ior 1.5, the glTF default
    for (const auto& [name, value] : mat.extensions) {
      if (name == "KHR_materials_emissive_strength") continue;
      if (name == "KHR_materials_ior") {
        double ior = number(value, "ior", 1.5);
        if (!(ior >= 1.0 && ior < 10.0)) fail("{}: {}: KHR_materials_ior ior {} must be in [1, 10)", file_, label, ior);
        specular = float(std::pow((ior - 1) / (ior + 1), 2) / 0.08);
      } else if (name == "KHR_materials_specular") {
        double f = number(value, "specularFactor", 1.0);
        if (!(f >= 0.0 && f <= 1.0)) fail("{}: {}: specularFactor {} must be in [0, 1]", file_, label, f);
        specular *= float(f);
        if (value.Has("specularColorFactor") || value.Has("specularTexture"))
          warn("{}: KHR_materials_specular's colour and textures are not supported", label);
      } else {
        warn("{}: extension {} is not supported; ignored", label, name);
      }
    }
    // glTF's own BRDF (spec Appendix B) is Lambertian plus GGX specular, mixed by Fresnel: with
    // no specular (KHR_materials_specular 0) and no metal that is exactly a Lambertian diffuse.
    // Otherwise `principled`, whose diffuse lobe is Burley's (retro-reflection at roughness 1).
    BSDFRef b = metallic == 0.f && specular == 0.f ? make_diffuse(base)
                                                   : make_principled(base, metallic, roughness, std::min(specular, 1.f));
    return mat.doubleSided ? make_twosided(b) : b;
  }

  TextureRef base_texture(const tinygltf::TextureInfo& info, RGB factor, const std::string& label) {
    TextureRef fallback = constant_texture(factor);
    if (size_t(info.index) >= m_.textures.size()) fail("{}: {}: texture {} does not exist", file_, label, info.index);
    if (info.texCoord != 0) warn("{}: base colour texture on TEXCOORD_{}: using TEXCOORD_0", label, info.texCoord);
    const tinygltf::Texture& t = m_.textures[size_t(info.index)];
    if (t.source < 0 || size_t(t.source) >= m_.images.size())
      fail("{}: {}: texture {} names no image", file_, label, info.index);
    const tinygltf::Image& img = m_.images[size_t(t.source)];
    if (img.uri.empty() || img.uri.rfind("data:", 0) == 0) {
      warn("{}: embedded images are not supported; using baseColorFactor", label);
      return fallback;
    }
    if (t.sampler >= 0 && size_t(t.sampler) < m_.samplers.size()) {
      const tinygltf::Sampler& s = m_.samplers[size_t(t.sampler)];
      if ((s.wrapS != -1 && s.wrapS != TINYGLTF_TEXTURE_WRAP_REPEAT) || (s.wrapT != -1 && s.wrapT != TINYGLTF_TEXTURE_WRAP_REPEAT))
        warn("{}: texture wrap modes other than repeat are not supported; using repeat", label);
    }
    std::string path = (dir_ / img.uri).string();
    Image decoded;
    try {
      decoded = read_image(path, true);
    } catch (const Error& e) {
      fail("{}: {}: {}", file_, label, e.what());
    }
    std::vector<RGB> texels = decoded.pixels;
    for (RGB& c : texels) c = c * factor;
    try {
      return std::make_shared<BitmapTexture>(img.uri, decoded.width, decoded.height, std::move(texels),
                                             BitmapTexture::Filter::Bilinear, Transform());
    } catch (const Error& e) {
      fail("{}: {}: {}", file_, label, e.what());
    }
  }

  void emission(int index, TriangleMesh& tm, const std::string& label) {
    if (index < 0 || size_t(index) >= m_.materials.size()) return;
    const tinygltf::Material& mat = m_.materials[size_t(index)];
    if (mat.emissiveFactor.size() < 3) return;
    RGB e(float(mat.emissiveFactor[0]), float(mat.emissiveFactor[1]), float(mat.emissiveFactor[2]));
    auto it = mat.extensions.find("KHR_materials_emissive_strength");
    if (it != mat.extensions.end()) e = e * float(number(it->second, "emissiveStrength", 1.0));
    if (e.has_negative() || !std::isfinite(e.luminance())) fail("{}: {}: the emission must be finite and >= 0", file_, label);
    if (e.max_component() <= 0.f) return;
    if (mat.doubleSided) warn("{}: a double-sided emissive material emits from its front side only", label);
    try {
      scene_.lights.push_back(make_area_light(tm, e));
    } catch (const Error& err) {
      fail("{}: {}: {}", file_, label, err.what());
    }
    tm.light = int(scene_.lights.size()) - 1;
  }

  // ---- cameras and lights ------------------------------------------------------------------------
  void camera(int index, const Transform& world) {
    if (size_t(index) >= m_.cameras.size()) fail("{}: camera {} does not exist", file_, index);
    if (have_camera_) {
      warn("camera {}: only the first camera of the hierarchy is used", index);
      return;
    }
    const tinygltf::Camera& c = m_.cameras[size_t(index)];
    have_camera_ = true;
    Camera& cam = scene_.camera;
    cam = Camera();
    cam.world_from_camera = world * half_turn_about_y();
    double yfov = c.perspective.yfov, aspect = c.perspective.aspectRatio;
    if (c.type != "perspective") {
      warn("camera {}: {} cameras are not supported; using a perspective camera with fov 45", index, c.type);
      yfov = 45.0 * kPi / 180.0;
      aspect = c.orthographic.ymag > 0 ? c.orthographic.xmag / c.orthographic.ymag : 0.0;
    } else {
      if (!(yfov > 0 && yfov < kPi)) fail("{}: camera {}: yfov {} must be in (0, pi)", file_, index, yfov);
      if (c.perspective.znear > 0) cam.near_clip = float(c.perspective.znear);
      if (c.perspective.zfar > c.perspective.znear) cam.far_clip = float(c.perspective.zfar);
    }
    cam.fov_deg = float(yfov * 180.0 / kPi);
    cam.fov_axis = FovAxis::Y;
    scene_.film.width = kDefaultFilmWidth;
    scene_.film.height = aspect > 0 ? int(std::lround(std::clamp(kDefaultFilmWidth / aspect, 1.0, 16384.0)))
                                    : kDefaultFilmWidth * 3 / 4;
    warn("glTF has no film: rendering {} x {} (--width/--height choose another)", scene_.film.width, scene_.film.height);
  }

  void light(int index, const Transform& world, int node_index) {
    if (index < 0 || size_t(index) >= m_.lights.size()) fail("{}: node {}: light {} does not exist", file_, node_index, index);
    const tinygltf::Light& l = m_.lights[size_t(index)];
    RGB color(1.f);
    if (l.color.size() >= 3) color = RGB(float(l.color[0]), float(l.color[1]), float(l.color[2]));
    RGB I = color * float(l.intensity);
    if (I.has_negative() || !std::isfinite(I.luminance())) fail("{}: light {}: the intensity must be finite and >= 0", file_, index);
    if (l.range > 0) warn("light {}: range {} is not supported (lights reach everywhere)", index, l.range);
    LightPtr light;
    try {
      if (l.type == "point") {
        light = make_point_light(world.point(Vec3(0.f)), I);
      } else if (l.type == "spot") {
        float outer = float(l.spot.outerConeAngle * 180.0 / kPi), inner = float(l.spot.innerConeAngle * 180.0 / kPi);
        if (!(outer > 0.f && outer <= 90.f && inner >= 0.f && inner <= outer))
          fail("{}: light {}: need 0 <= innerConeAngle <= outerConeAngle <= pi/2", file_, index);
        warn("light {}: the spot's falloff between the cone angles is Mitsuba's, not glTF's", index);
        light = make_spot_light(world * half_turn_about_y(), I, outer, inner);
      } else if (l.type == "directional") {
        Vec3 d = world.vector(Vec3(0.f, 0.f, -1.f));
        if (!(length(d) > 0.f)) fail("{}: light {}: the direction is zero", file_, index);
        light = make_directional_light(normalize(d), I);
      } else {
        warn("light {}: type '{}' is not supported; ignored", index, l.type);
        return;
      }
    } catch (const Error& e) {
      std::string what = e.what();
      if (what.rfind(file_, 0) == 0) throw;
      fail("{}: light {}: {}", file_, index, what);
    }
    scene_.lights.push_back(std::move(light));
  }

  void default_camera() {
    AABB box;
    for (const TriangleMesh& tm : scene_.meshes) box.expand(tm.bounds());
    scene_.film.width = kDefaultFilmWidth;
    scene_.film.height = kDefaultFilmWidth * 3 / 4;
    if (!box.valid()) {
      warn("no camera and no geometry: a default camera at the origin");
      return;
    }
    Vec3 eye = frame_box(scene_.camera, box, scene_.film.width, scene_.film.height, 45.f);
    warn("no camera; default camera at {} looking along -z at the bounding-box centre {}, fov 45 deg horizontal",
         to_string(eye), to_string(box.center()));
  }

  Scene& scene_;
  const tinygltf::Model& m_;
  std::string file_;
  std::filesystem::path dir_;
  std::map<int, int> materials_;  // glTF material -> scene.bsdfs
  bool have_camera_ = false;
};

}  // namespace

Scene load_gltf(const std::string& path, const LoadOptions& opts) {
  Scene scene;
  scene.source = path;
  scene.film.filter = FilterKind::Box;
  scene.spp = 16;
  for (const auto& [name, value] : opts.defines)
    scene.warnings.add("{}: the define {}={} is ignored (a glTF scene has no $parameters)", path, name, value);
  std::string bytes = read_regular_file(path, kMaxBinaryBytes, "glTF file");
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keep_image_undecoded, nullptr);
  loader.SetFsCallbacks(tinygltf::FsCallbacks{file_exists_cb, expand_path_cb, read_file_cb, write_file_cb, nullptr});
  tinygltf::Model model;
  std::string err, warn;
  std::string base = std::filesystem::path(path).parent_path().string();
  bool binary = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  if (bytes.size() > std::numeric_limits<unsigned int>::max()) fail("'{}': the file is too large", path);
  bool ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                                 static_cast<unsigned int>(bytes.size()), base)
                   : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), static_cast<unsigned int>(bytes.size()),
                                                base);
  auto trim = [](std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    return s;
  };
  if (!warn.empty()) scene.warnings.add("{}: tinygltf: {}", path, trim(warn));
  if (!ok || !err.empty()) fail("'{}': not a valid glTF 2.0 file: {}", path, err.empty() ? std::string("unknown error") : trim(err));
  GltfBuilder(scene, model, path).build();
  return scene;
}

}  // namespace ml
