// Mitsuba 3 XML writer (mitsuba_xml_writer.h). The element and parameter names are the ones
// mitsuba_xml*.cpp read; uvs and to_uv are turned back into Mitsuba's convention (v down, the
// conjugation by F(u, v) = (u, 1 - v) that mitsuba_xml_materials.cpp explains).
#include "io/mitsuba_xml_writer.h"

#include <cstring>
#include <filesystem>
#include <memory>
#include <vector>

#include "core/atomic_file.h"
#include "core/image.h"
#include "scene/bsdf_visitor.h"
#include "scene/bsdfs/conductor.h"
#include "scene/bsdfs/dielectric.h"
#include "scene/bsdfs/diffuse.h"
#include "scene/bsdfs/phong.h"
#include "scene/bsdfs/plastic.h"
#include "scene/bsdfs/principled.h"
#include "scene/bsdfs/rough_conductor.h"
#include "scene/bsdfs/rough_plastic.h"
#include "scene/bsdfs/thin_dielectric.h"
#include "scene/bsdfs/twosided.h"
#include "scene/light.h"

namespace ml {

namespace {

namespace fs = std::filesystem;

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string num(float v) { return fmt::format("{}", v); }  // shortest round-trip form
std::string rgb(RGB c) { return fmt::format("{}, {}, {}", num(c.r), num(c.g), num(c.b)); }
std::string matrix(const Transform& t) {
  std::string s;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      if (!s.empty()) s += ' ';
      s += fmt::format("{}", t.matrix()(r, c));
    }
  return s;
}
Transform flip_v() { return Transform::translate(Vec3(0.f, 1.f, 0.f)) * Transform::scale(Vec3(1.f, -1.f, 1.f)); }

// The files beside the XML, committed together at the end.
class Outputs {
 public:
  Outputs(const std::string& xml_path) {
    fs::path p(xml_path);
    folder_name_ = p.stem().string() + "-files";
    folder_ = p.parent_path() / folder_name_;
  }
  // A new file in the folder; returns its name relative to the XML.
  std::string add(const std::string& name, const std::string& bytes) {
    if (!created_) add_folder();
    files_.push_back(std::make_unique<AtomicFile>((folder_ / name).string()));
    files_.back()->write(bytes.data(), bytes.size());
    return folder_name_ + "/" + name;
  }
  std::string add_image(const std::string& name, const Image& img) {
    if (!created_) add_folder();
    files_.push_back(std::make_unique<AtomicFile>((folder_ / name).string()));
    write_image_to(*files_.back(), img);
    return folder_name_ + "/" + name;
  }
  void commit() {
    for (auto& f : files_) f->commit();
  }

 private:
  void add_folder() {
    std::error_code ec;
    fs::create_directories(folder_, ec);
    if (ec) fail("cannot create the folder '{}': {}", folder_.string(), ec.message());
    created_ = true;
  }
  std::string folder_name_;
  fs::path folder_;
  bool created_ = false;
  std::vector<std::unique_ptr<AtomicFile>> files_;
};

std::string ply_bytes(const TriangleMesh& m) {
  bool normals = !m.normals.empty(), uvs = !m.uvs.empty();
  std::string h = fmt::format("ply\nformat binary_little_endian 1.0\ncomment {} (manylight convert)\nelement vertex {}\n"
                              "property float x\nproperty float y\nproperty float z\n",
                              m.name.find('\n') == std::string::npos ? m.name : std::string("mesh"), m.positions.size());
  if (normals) h += "property float nx\nproperty float ny\nproperty float nz\n";
  if (uvs) h += "property float u\nproperty float v\n";
  h += fmt::format("element face {}\nproperty list uchar int vertex_indices\nend_header\n", m.triangle_count());
  std::string b = h;
  auto put = [&](const void* p, size_t n) { b.append(static_cast<const char*>(p), n); };
  for (size_t i = 0; i < m.positions.size(); ++i) {
    put(&m.positions[i], 12);
    if (normals) put(&m.normals[i], 12);
    if (uvs) {
      float uv[2] = {m.uvs[i].x, 1.f - m.uvs[i].y};  // Mitsuba reads PLY uvs with v down
      put(uv, 8);
    }
  }
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    unsigned char three = 3;
    put(&three, 1);
    for (int k = 0; k < 3; ++k) {
      int32_t v = int32_t(m.indices[t * 3 + size_t(k)]);
      put(&v, 4);
    }
  }
  return b;
}

class XmlWriter final : public BSDFVisitor {
 public:
  XmlWriter(Outputs& out, Warnings& w) : out_(out), warnings_(w) {}

  std::string bsdf(const BSDF& b, const std::string& id, int indent) {
    std::string saved = std::move(text_);
    int saved_indent = indent_;
    text_.clear();
    indent_ = indent;
    id_ = id;
    b.accept(*this);
    std::string r = std::move(text_);
    text_ = std::move(saved);
    indent_ = saved_indent;
    return r;
  }
  std::string texture(const TextureRef& t, const std::string& name) {
    std::string pad(size_t(indent_ + 2), ' ');
    if (auto* c = dynamic_cast<const ConstantTexture*>(t.get()))
      return fmt::format("{}<rgb name=\"{}\" value=\"{}\"/>\n", pad, name, rgb(c->value()));
    if (auto* bt = dynamic_cast<const BitmapTexture*>(t.get())) {
      Image img(bt->width(), bt->height());
      img.pixels = bt->texels();
      std::string file = out_.add_image(fmt::format("texture_{:03}.exr", textures_++), img);
      Transform m = flip_v() * bt->to_uv() * flip_v();
      return fmt::format("{0}<texture type=\"bitmap\" name=\"{1}\">\n{0}  <string name=\"filename\" value=\"{2}\"/>\n"
                         "{0}  <boolean name=\"raw\" value=\"true\"/>\n{0}  <string name=\"filter_type\" value=\"{3}\"/>\n"
                         "{0}  <transform name=\"to_uv\"><matrix value=\"{4}\"/></transform>\n{0}</texture>\n",
                         pad, name, esc(file), bt->filter() == BitmapTexture::Filter::Nearest ? "nearest" : "bilinear",
                         matrix(m));
    }
    if (auto* ct = dynamic_cast<const CheckerboardTexture*>(t.get())) {
      Transform m = ct->to_uv() * flip_v();
      return fmt::format("{0}<texture type=\"checkerboard\" name=\"{1}\">\n{0}  <rgb name=\"color0\" value=\"{2}\"/>\n"
                         "{0}  <rgb name=\"color1\" value=\"{3}\"/>\n{0}  <transform name=\"to_uv\"><matrix value=\"{4}\"/>"
                         "</transform>\n{0}</texture>\n",
                         pad, name, rgb(ct->color0()), rgb(ct->color1()), matrix(m));
    }
    warnings_.add("convert: texture {} is not writable; its mean is written", t->to_string());
    return fmt::format("{}<rgb name=\"{}\" value=\"{}\"/>\n", pad, name, rgb(t->mean()));
  }

  void visit(const Diffuse& b) override { open("diffuse") << texture(b.reflectance(), "reflectance"), close(); }
  void visit(const TwoSided& b) override {
    open("twosided");
    text_ += bsdf(b.inner(), "", indent_ + 2);
    close();
  }
  void visit(const Phong& b) override {
    open("phong") << texture(b.kd(), "diffuse_reflectance") << texture(b.ks(), "specular_reflectance");
    value("float", "exponent", num(b.exponent()));
    close();
  }
  void visit(const Conductor& b) override {
    open("conductor");
    value("rgb", "eta", rgb(b.eta()));
    value("rgb", "k", rgb(b.k()));
    text_ += texture(b.specular_reflectance(), "specular_reflectance");
    close();
  }
  void visit(const RoughConductor& b) override {
    open("roughconductor");
    distribution(b.distribution(), true);
    value("rgb", "eta", rgb(b.eta()));
    value("rgb", "k", rgb(b.k()));
    text_ += texture(b.specular_reflectance(), "specular_reflectance");
    close();
  }
  void visit(const Plastic& b) override {
    open("plastic");
    value("float", "int_ior", num(b.eta()));
    value("float", "ext_ior", "1");
    text_ += texture(b.diffuse_reflectance(), "diffuse_reflectance") + texture(b.specular_reflectance(), "specular_reflectance");
    value("boolean", "nonlinear", b.nonlinear() ? "true" : "false");
    close();
  }
  void visit(const RoughPlastic& b) override {
    open("roughplastic");
    distribution(b.distribution(), false);
    value("float", "int_ior", num(b.eta()));
    value("float", "ext_ior", "1");
    text_ += texture(b.diffuse_reflectance(), "diffuse_reflectance") + texture(b.specular_reflectance(), "specular_reflectance");
    value("boolean", "nonlinear", b.nonlinear() ? "true" : "false");
    close();
  }
  void visit(const Dielectric& b) override { dielectric("dielectric", b.eta(), b.specular_reflectance(), b.specular_transmittance()); }
  void visit(const ThinDielectric& b) override {
    dielectric("thindielectric", b.eta(), b.specular_reflectance(), b.specular_transmittance());
  }
  void visit(const Principled& b) override {
    open("principled") << texture(b.base_color(), "base_color");
    value("float", "metallic", num(b.metallic()));
    value("float", "roughness", num(b.roughness()));
    value("float", "specular", num(b.specular()));
    close();
  }

 private:
  XmlWriter& open(const char* type) {
    text_ += fmt::format("{}<bsdf type=\"{}\"{}>\n", std::string(size_t(indent_), ' '), type,
                         id_.empty() ? "" : fmt::format(" id=\"{}\"", id_));
    id_.clear();
    return *this;
  }
  XmlWriter& operator<<(const std::string& s) {
    text_ += s;
    return *this;
  }
  void close() { text_ += std::string(size_t(indent_), ' ') + "</bsdf>\n"; }
  void value(const char* tag, const char* name, const std::string& v) {
    text_ += fmt::format("{}<{} name=\"{}\" value=\"{}\"/>\n", std::string(size_t(indent_ + 2), ' '), tag, name, v);
  }
  void distribution(const Microfacet& d, bool anisotropic_ok) {
    value("string", "distribution", d.type() == MicrofacetType::GGX ? "ggx" : "beckmann");
    if (anisotropic_ok && d.is_anisotropic()) {
      value("float", "alpha_u", num(d.alpha_u()));
      value("float", "alpha_v", num(d.alpha_v()));
    } else {
      value("float", "alpha", num(d.alpha_u()));
    }
  }
  void dielectric(const char* type, float eta, const TextureRef& r, const TextureRef& t) {
    open(type);
    value("float", "int_ior", num(eta));
    value("float", "ext_ior", "1");
    text_ += texture(r, "specular_reflectance") + texture(t, "specular_transmittance");
    close();
  }

  Outputs& out_;
  Warnings& warnings_;
  std::string text_, id_;
  int indent_ = 2;
  int textures_ = 0;
};

const char* fov_axis_name(FovAxis a) {
  switch (a) {
    case FovAxis::X: return "x";
    case FovAxis::Y: return "y";
    case FovAxis::Diagonal: return "diagonal";
    case FovAxis::Smaller: return "smaller";
    case FovAxis::Larger: return "larger";
  }
  return "x";
}

std::string param_tag(const std::string& v) {
  char* end = nullptr;
  std::strtol(v.c_str(), &end, 10);
  if (!v.empty() && *end == '\0') return "integer";
  std::strtod(v.c_str(), &end);
  if (!v.empty() && *end == '\0') return "float";
  if (v == "true" || v == "false") return "boolean";
  return "string";
}

std::string comment(const std::string& s) {
  std::string o;
  for (char c : s) o += (c == '-' && !o.empty() && o.back() == '-') ? ' ' : c;  // no "--" inside a comment
  return esc(o);
}

}  // namespace

void write_mitsuba_xml(const Scene& scene, const std::string& xml_path, Warnings& warnings) {
  if (fs::path(xml_path).extension() != ".xml") fail("convert: the output '{}' must end in .xml", xml_path);
  AtomicFile::check_writable(xml_path, "convert output");
  Outputs out(xml_path);
  XmlWriter xw(out, warnings);
  std::string x = fmt::format("<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<!-- {} written by manylight convert -->\n"
                              "<scene version=\"3.0.0\">\n",
                              comment(scene.source));
  x += fmt::format("  <integrator type=\"{}\">\n", esc(scene.integrator.type));
  for (const auto& [k, v] : scene.integrator.params)
    x += fmt::format("    <{0} name=\"{1}\" value=\"{2}\"/>\n", param_tag(v), esc(k), esc(v));
  x += "  </integrator>\n";
  const Camera& cam = scene.camera;
  const FilmDesc& film = scene.film;
  x += fmt::format("  <sensor type=\"{}\">\n    <float name=\"fov\" value=\"{}\"/>\n    <string name=\"fov_axis\" value=\"{}\"/>\n"
                   "    <float name=\"near_clip\" value=\"{}\"/>\n    <float name=\"far_clip\" value=\"{}\"/>\n",
                   cam.aperture_radius > 0.f ? "thinlens" : "perspective", num(cam.fov_deg), fov_axis_name(cam.fov_axis),
                   num(cam.near_clip), num(cam.far_clip));
  if (cam.aperture_radius > 0.f)
    x += fmt::format("    <float name=\"aperture_radius\" value=\"{}\"/>\n    <float name=\"focus_distance\" value=\"{}\"/>\n",
                     num(cam.aperture_radius), num(cam.focus_distance));
  x += fmt::format("    <transform name=\"to_world\"><matrix value=\"{}\"/></transform>\n", matrix(cam.world_from_camera));
  x += fmt::format("    <sampler type=\"independent\"><integer name=\"sample_count\" value=\"{}\"/></sampler>\n", scene.spp);
  x += fmt::format("    <film type=\"hdrfilm\">\n      <integer name=\"width\" value=\"{}\"/>\n"
                   "      <integer name=\"height\" value=\"{}\"/>\n", film.width, film.height);
  switch (film.filter) {
    case FilterKind::Box:
    case FilterKind::Tent:
      x += fmt::format("      <rfilter type=\"{}\"><float name=\"radius\" value=\"{}\"/></rfilter>\n",
                       film.filter == FilterKind::Box ? "box" : "tent", num(film.filter_radius));
      break;
    case FilterKind::Gaussian:
      if (film.filter_radius != 4.f * film.gaussian_stddev)
        warnings.add("convert: the gaussian filter's radius {} is written as Mitsuba's 4 standard deviations ({})",
                     film.filter_radius, 4.f * film.gaussian_stddev);
      x += fmt::format("      <rfilter type=\"gaussian\"><float name=\"stddev\" value=\"{}\"/></rfilter>\n",
                       num(film.gaussian_stddev));
      break;
  }
  x += "    </film>\n  </sensor>\n";
  for (size_t i = 0; i < scene.bsdfs.size(); ++i) x += xw.bsdf(*scene.bsdfs[i], fmt::format("bsdf_{}", i), 2);
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    const TriangleMesh& m = scene.meshes[i];
    std::string file = out.add(fmt::format("mesh_{:04}.ply", i), ply_bytes(m));
    x += fmt::format("  <!-- {} -->\n  <shape type=\"ply\">\n    <string name=\"filename\" value=\"{}\"/>\n", comment(m.name),
                     esc(file));
    if (m.normals.empty()) x += "    <boolean name=\"face_normals\" value=\"true\"/>\n";
    if (m.bsdf >= 0) x += fmt::format("    <ref id=\"bsdf_{}\"/>\n", m.bsdf);
    if (m.light >= 0) {
      LightParams p = scene.lights[size_t(m.light)]->params();
      x += fmt::format("    <emitter type=\"area\"><rgb name=\"radiance\" value=\"{}\"/></emitter>\n", rgb(p.value));
    }
    x += "  </shape>\n";
  }
  int envmaps = 0;
  for (const LightPtr& l : scene.lights) {
    LightParams p = l->params();
    switch (p.kind) {
      case LightKind::Area: break;  // with its shape
      case LightKind::Point:
        x += fmt::format("  <emitter type=\"point\">\n    <point name=\"position\" x=\"{}\" y=\"{}\" z=\"{}\"/>\n"
                         "    <rgb name=\"intensity\" value=\"{}\"/>\n  </emitter>\n",
                         num(p.position.x), num(p.position.y), num(p.position.z), rgb(p.value));
        break;
      case LightKind::Spot: {
        Vec3 t = p.position + p.direction;
        Vec3 up = std::abs(p.direction.y) < 0.9f ? Vec3(0, 1, 0) : Vec3(1, 0, 0);
        x += fmt::format("  <emitter type=\"spot\">\n    <transform name=\"to_world\"><lookat origin=\"{}, {}, {}\" "
                         "target=\"{}, {}, {}\" up=\"{}, {}, {}\"/></transform>\n    <rgb name=\"intensity\" value=\"{}\"/>\n"
                         "    <float name=\"cutoff_angle\" value=\"{}\"/>\n    <float name=\"beam_width\" value=\"{}\"/>\n"
                         "  </emitter>\n",
                         num(p.position.x), num(p.position.y), num(p.position.z), num(t.x), num(t.y), num(t.z), num(up.x),
                         num(up.y), num(up.z), rgb(p.value), num(p.cutoff_deg), num(p.beam_deg));
        break;
      }
      case LightKind::Directional:
        x += fmt::format("  <emitter type=\"directional\">\n    <vector name=\"direction\" x=\"{}\" y=\"{}\" z=\"{}\"/>\n"
                         "    <rgb name=\"irradiance\" value=\"{}\"/>\n  </emitter>\n",
                         num(p.direction.x), num(p.direction.y), num(p.direction.z), rgb(p.value));
        break;
      case LightKind::Constant:
        x += fmt::format("  <emitter type=\"constant\"><rgb name=\"radiance\" value=\"{}\"/></emitter>\n", rgb(p.value));
        break;
      case LightKind::Envmap: {
        Image img(p.width, p.height);
        img.pixels = *p.texels;
        std::string file = out.add_image(fmt::format("envmap_{}.exr", envmaps++), img);
        x += fmt::format("  <emitter type=\"envmap\">\n    <string name=\"filename\" value=\"{}\"/>\n"
                         "    <float name=\"scale\" value=\"{}\"/>\n    <transform name=\"to_world\"><matrix value=\"{}\"/>"
                         "</transform>\n  </emitter>\n",
                         esc(file), num(p.scale), matrix(p.world_from_light));
        break;
      }
    }
  }
  x += "</scene>\n";
  AtomicFile xml(xml_path);
  xml.write(x.data(), x.size());
  out.commit();
  xml.commit();
}

}  // namespace ml
