// pbrt-v4 scenes -> Scene: the directives of pbrt-v4's scene format (pbrt-v4
// src/pbrt/scene.cpp, BasicSceneBuilder) over the parser's directive stream: the current
// transformation matrix and graphics state (AttributeBegin/End, named coordinate systems,
// ReverseOrientation), the camera, film, sampler, filter and integrator, named materials and
// textures, shapes with their area lights, lights, and object instances. What is not
// represented is a warning naming the file and line (pbrt_build.h has the conventions).
#include <cmath>
#include <filesystem>

#include "io/loaders.h"
#include "io/pbrt_build.h"
#include "io/shapes.h"
#include "scene/bsdfs.h"
#include "scene/lights.h"

namespace ml {

namespace pbrt {

std::string LoaderContext::resolve_file(const ParamList& params, const Param& at, const std::string& name) const {
  std::filesystem::path p(name);
  if (!p.is_absolute()) p = std::filesystem::path(main_dir) / p;
  if (!std::filesystem::exists(p)) params.fail_param(at, fmt::format("file '{}' not found", p.string()));
  return p.string();
}

std::shared_ptr<const Image> LoaderContext::image(const ParamList& params, const Param& at, const std::string& path,
                                                  bool srgb) {
  std::string key = (srgb ? "srgb:" : "linear:") + path;
  auto it = textures.images.find(key);
  if (it != textures.images.end()) return it->second;
  std::shared_ptr<const Image> img;
  try {
    img = std::make_shared<const Image>(read_image(path, srgb));
  } catch (const Error& e) {
    params.fail_param(at, e.what());
  }
  if (img->width <= 0 || img->height <= 0) params.fail_param(at, fmt::format("image '{}' is empty", path));
  textures.images.emplace(key, img);
  return img;
}

namespace {

constexpr int kMaxFilmSide = 16384;
constexpr int kMaxAttributeDepth = 1 << 16;

struct GraphicsState {
  Transform ctm;  // world (or, before WorldBegin, camera) from object
  bool reverse = false;
  int material = -1;  // index into scene.bsdfs; -1: pbrt's default diffuse 0.5
  std::optional<AreaLightDesc> area_light;
};

// pbrt's Transform [16] lists the matrix by columns.
Transform matrix_from(const Directive& d) {
  Mat4 m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = d.numbers[size_t(c * 4 + r)];
  return Transform(m);
}

class SceneBuilder {
 public:
  SceneBuilder(LoaderContext& ctx) : ctx_(ctx), scene_(ctx.scene) {}

  void handle(Directive& d) {
    try {
      dispatch(d);
    } catch (const Error& e) {
      std::string what = e.what();
      if (what.rfind(*d.loc.file + ":", 0) == 0) throw;  // already names a line of this file
      fail("{}: {}: {}", d.loc.str(), d.name, what);
    }
  }

  void finish(const std::string& path) {
    if (!camera_seen_) {
      scene_.warnings.add("{}: the scene has no Camera; using pbrt's default (perspective, fov 90, at the origin looking "
                          "along +z)", path);
      set_camera(Transform(), 90.f);
    }
    if (!stack_.empty())
      scene_.warnings.add("{}: {} AttributeBegin without AttributeEnd at the end of the scene", path, stack_.size());
    if (in_object_) scene_.warnings.add("{}: ObjectBegin \"{}\" without ObjectEnd", path, object_name_);
    scene_.camera.width = scene_.film.width;
    scene_.camera.height = scene_.film.height;
  }

 private:
  Warnings& warnings() { return scene_.warnings; }

  void warn(const Directive& d, const std::string& msg) { warnings().add("{}: {}: {}", d.loc.str(), d.name, msg); }

  void apply(const Directive& d, const Transform& t, bool concat) {
    if (active_end_only_) return;  // motion blur: the end transform is not rendered
    gs_.ctm = concat ? gs_.ctm * t : t;
    (void)d;
  }

  void dispatch(Directive& d) {
    const std::string& n = d.name;
    ParamList& p = d.params;
    if (n == "Identity") apply(d, Transform(), false);
    else if (n == "Translate") apply(d, Transform::translate(Vec3(float(d.numbers[0]), float(d.numbers[1]), float(d.numbers[2]))), true);
    else if (n == "Scale") {
      if (d.numbers[0] == 0 || d.numbers[1] == 0 || d.numbers[2] == 0) fail("{}: Scale by zero", d.loc.str());
      apply(d, Transform::scale(Vec3(float(d.numbers[0]), float(d.numbers[1]), float(d.numbers[2]))), true);
    }
    else if (n == "Rotate")
      apply(d, Transform::rotate(float(d.numbers[0]), Vec3(float(d.numbers[1]), float(d.numbers[2]), float(d.numbers[3]))), true);
    else if (n == "LookAt") {
      auto v = [&](int i) { return Vec3(float(d.numbers[size_t(i)]), float(d.numbers[size_t(i + 1)]), float(d.numbers[size_t(i + 2)])); };
      // pbrt's LookAt is camera-from-world; Mitsuba's lookat (the same frame) is its inverse.
      apply(d, Transform::lookat(v(0), v(3), v(6)).inverse(), true);
    } else if (n == "Transform") apply(d, matrix_from(d), false);
    else if (n == "ConcatTransform") apply(d, matrix_from(d), true);
    else if (n == "CoordinateSystem") named_frames_[d.strings[0]] = gs_.ctm;
    else if (n == "CoordSysTransform") {
      auto it = named_frames_.find(d.strings[0]);
      if (it == named_frames_.end()) warn(d, fmt::format("no coordinate system named '{}'; ignored", d.strings[0]));
      else gs_.ctm = it->second;
    } else if (n == "TransformTimes") {
      warn(d, "motion blur is not supported; ignored");
    } else if (n == "ActiveTransform") {
      if (d.word != "StartTime" && d.word != "EndTime" && d.word != "All")
        fail("{}: ActiveTransform needs StartTime, EndTime or All, not '{}'", d.loc.str(), d.word);
      if (d.word != "All") warn(d, "motion blur is not supported; the start-time transforms are rendered");
      active_end_only_ = d.word == "EndTime";
    } else if (n == "ReverseOrientation") gs_.reverse = !gs_.reverse;
    else if (n == "AttributeBegin" || n == "TransformBegin") push(d, n == "TransformBegin");
    else if (n == "AttributeEnd" || n == "TransformEnd") pop(d, n == "TransformEnd");
    else if (n == "WorldBegin") {
      gs_.ctm = Transform();
      named_frames_["world"] = gs_.ctm;
    } else if (n == "WorldEnd") {
    } else if (n == "Camera") camera(d, p);
    else if (n == "Film") film(p);
    else if (n == "Sampler") sampler(d, p);
    else if (n == "PixelFilter") filter(d, p);
    else if (n == "Integrator" || n == "SurfaceIntegrator") integrator(d, p);
    else if (n == "Accelerator") p.ignore_all();  // no effect on the image
    else if (n == "ColorSpace") {
      if (d.strings[0] != "srgb") warn(d, fmt::format("colour space '{}' is not supported; colours are read as sRGB", d.strings[0]));
    } else if (n == "Option") {
      p.ignore_all();
      warn(d, "options are not used");
    } else if (n == "Attribute") {
      p.ignore_all();
      warn(d, "default parameters by Attribute are not supported; ignored");
    } else if (n == "MakeNamedMedium" || n == "MediumInterface") {
      p.ignore_all();
      warn(d, "participating media are not supported yet; ignored");
    } else if (n == "Texture") build_texture(ctx_, d, p);
    else if (n == "Material") gs_.material = add_bsdf(build_material(ctx_, d.strings[0], p));
    else if (n == "MakeNamedMaterial") {
      const Param* tp = p.find("type");
      std::string type = p.get_string("type", "");
      if (!tp) p.fail("a named material needs \"string type\"");
      if (named_materials_.count(d.strings[0])) warn(d, fmt::format("material '{}' redefined", d.strings[0]));
      named_materials_[d.strings[0]] = add_bsdf(build_material(ctx_, type, p));
    } else if (n == "NamedMaterial") {
      auto it = named_materials_.find(d.strings[0]);
      if (it == named_materials_.end()) fail("{}: NamedMaterial: no material named '{}' is defined", d.loc.str(), d.strings[0]);
      gs_.material = it->second;
    } else if (n == "AreaLightSource") gs_.area_light = read_area_light(ctx_, d, p);
    else if (n == "LightSource") build_light(ctx_, d.strings[0], p, gs_.ctm);
    else if (n == "Shape") shape(d, p);
    else if (n == "ObjectBegin") object_begin(d);
    else if (n == "ObjectEnd") object_end(d);
    else if (n == "ObjectInstance") object_instance(d);
    else fail("{}: directive {} is not handled", d.loc.str(), n);  // the parser's table lists more than this
  }

  void push(const Directive& d, bool transform_only) {
    if (stack_.size() >= size_t(kMaxAttributeDepth)) fail("{}: attributes nested too deep", d.loc.str());
    stack_.push_back({gs_, transform_only});
  }
  void pop(const Directive& d, bool transform_only) {
    if (stack_.empty()) fail("{}: {} without a matching begin", d.loc.str(), d.name);
    if (stack_.back().transform_only != transform_only)
      fail("{}: {} closes a {}", d.loc.str(), d.name, stack_.back().transform_only ? "TransformBegin" : "AttributeBegin");
    if (transform_only) gs_.ctm = stack_.back().state.ctm;
    else gs_ = stack_.back().state;
    stack_.pop_back();
  }

  int add_bsdf(BSDFRef b) {
    scene_.bsdfs.push_back(std::move(b));
    return int(scene_.bsdfs.size()) - 1;
  }
  int material_index() {
    if (gs_.material >= 0) return gs_.material;
    if (default_material_ < 0) default_material_ = add_bsdf(make_twosided(make_diffuse(constant_texture(RGB(0.5f)))));
    return default_material_;
  }

  // ---- camera, film, sampler, filter, integrator -----------------------------------------
  void set_camera(const Transform& camera_from_world, float fov) {
    Camera& cam = scene_.camera;
    cam = Camera();
    // pbrt's camera space has +x to the image's right, ours (Mitsuba's) to its left.
    cam.world_from_camera = camera_from_world.inverse() * Transform::scale(Vec3(-1.f, 1.f, 1.f));
    cam.fov_deg = fov;
    cam.fov_axis = FovAxis::Smaller;  // pbrt's fov spans the shorter image axis
  }

  void camera(const Directive& d, ParamList& p) {
    if (camera_seen_) warn(d, "a second Camera replaces the first");
    camera_seen_ = true;
    if (d.strings[0] != "perspective")
      warn(d, fmt::format("camera type '{}' is not supported; using a perspective camera", d.strings[0]));
    float fov = p.get_float("fov", 90.f);
    if (!(fov > 0.f && fov < 180.f)) p.fail(fmt::format("fov {} must be in (0, 180) degrees", fov));
    set_camera(gs_.ctm, fov);
    named_frames_["camera"] = gs_.ctm.inverse();
    float lens = p.get_float("lensradius", 0.f);
    if (lens > 0.f) {
      scene_.camera.aperture_radius = lens;
      scene_.camera.focus_distance = p.get_float("focaldistance", 1e6f);
      if (!(scene_.camera.focus_distance > 0.f)) p.fail("focaldistance must be > 0");
    } else {
      p.ignore("focaldistance");
    }
    for (const char* n : {"shutteropen", "shutterclose"}) p.ignore(n);
    p.report_unused(warnings());
  }

  void film(ParamList& p) {
    FilmDesc& f = scene_.film;
    f.width = p.get_int("xresolution", 1280);
    f.height = p.get_int("yresolution", 720);
    if (f.width <= 0 || f.height <= 0 || f.width > kMaxFilmSide || f.height > kMaxFilmSide ||
        (long long)f.width * f.height > (1LL << 26))
      p.fail(fmt::format("film size {} x {} must be positive, at most {} per side and 2^26 pixels", f.width, f.height,
                         kMaxFilmSide));
    // Output choices: the command picks the format from the output's extension.
    for (const char* n : {"filename", "savefp16", "writefp16", "diagonal"}) p.ignore(n);
    p.report_unused(warnings());
  }

  void sampler(const Directive& d, ParamList& p) {
    int spp = p.get_int("pixelsamples", 16);
    if (spp <= 0) p.fail(fmt::format("pixelsamples {} must be positive", spp));
    scene_.spp = spp;
    if (d.strings[0] != "independent")
      warn(d, fmt::format("sampler '{}' is not supported; using independent sampling with the same count", d.strings[0]));
    for (const char* n : {"randomization", "seed", "jitter", "dimensions", "xsamples", "ysamples"}) p.ignore(n);
    p.report_unused(warnings());
  }

  void filter(const Directive& d, ParamList& p) {
    FilmDesc& f = scene_.film;
    const std::string& type = d.strings[0];
    float def = type == "box" ? 0.5f : type == "gaussian" ? 1.5f : type == "sinc" ? 4.f : 2.f;
    // pbrt-v3 wrote the radii as xwidth / ywidth.
    float rx = p.get_float("xradius", p.get_float("xwidth", def)), ry = p.get_float("yradius", p.get_float("ywidth", def));
    if (!(rx > 0.f && ry > 0.f)) p.fail("the filter radii must be > 0");
    if (rx != ry) warn(d, fmt::format("a filter of radii {} x {} is rendered with radius {} in both", rx, ry, rx));
    f.filter_radius = rx;
    if (type == "box") {
      f.filter = FilterKind::Box;
    } else if (type == "triangle") {
      f.filter = FilterKind::Tent;
    } else {
      f.filter = FilterKind::Gaussian;
      f.gaussian_stddev = p.get_float("sigma", 0.5f);
      if (!(f.gaussian_stddev > 0.f)) p.fail("sigma must be > 0");
      if (type != "gaussian") {
        warn(d, fmt::format("filter '{}' is not supported; using a gaussian (sigma 0.5) of the same radius", type));
        p.ignore_all();
      }
    }
    p.report_unused(warnings());
  }

  void integrator(const Directive& d, ParamList& p) {
    scene_.integrator.type = d.strings[0];
    scene_.integrator.params.clear();
    int depth = p.get_int("maxdepth", 5);
    if (depth < 0) p.fail(fmt::format("maxdepth {} must be >= 0", depth));
    // pbrt counts bounces (1 = direct light); Mitsuba's max_depth counts path vertices (2).
    scene_.integrator.params["max_depth"] = std::to_string(depth + 1);
    p.report_unused(warnings());
  }

  // ---- shapes and instances -------------------------------------------------------------------
  void shape(const Directive& d, ParamList& p) {
    std::vector<TriangleMesh> meshes = build_shape(ctx_, d.strings[0], p, gs_.ctm, gs_.reverse);
    for (TriangleMesh& m : meshes) {
      m.bsdf = material_index();
      if (gs_.area_light) {
        if (in_object_) {
          warn(d, "area lights in object instances are not supported (as in pbrt-v4); not emitting");
        } else {
          RGB L = gs_.area_light->radiance;
          if (gs_.area_light->power > 0.f && L.luminance() > 0.f && m.surface_area() > 0.f)
            L = L * (gs_.area_light->power / (kPi * m.surface_area() * L.luminance()));
          try {
            scene_.lights.push_back(make_area_light(m, L));
          } catch (const Error& e) {
            fail("{}: Shape: {}", d.loc.str(), e.what());
          }
          m.light = int(scene_.lights.size()) - 1;
        }
      }
      (in_object_ ? objects_[object_name_] : scene_.meshes).push_back(std::move(m));
    }
  }

  void object_begin(const Directive& d) {
    if (in_object_) fail("{}: ObjectBegin \"{}\" inside ObjectBegin \"{}\"", d.loc.str(), d.strings[0], object_name_);
    push(d, false);
    in_object_ = true;
    object_name_ = d.strings[0];
    if (objects_.count(object_name_)) warn(d, fmt::format("object '{}' redefined", object_name_));
    objects_[object_name_].clear();
  }
  void object_end(const Directive& d) {
    if (!in_object_) fail("{}: ObjectEnd without ObjectBegin", d.loc.str());
    in_object_ = false;
    pop(d, false);
  }
  void object_instance(const Directive& d) {
    if (in_object_) fail("{}: ObjectInstance inside an object definition", d.loc.str());
    auto it = objects_.find(d.strings[0]);
    if (it == objects_.end()) fail("{}: ObjectInstance: no object named '{}'", d.loc.str(), d.strings[0]);
    for (const TriangleMesh& src : it->second) {
      TriangleMesh m = src;
      transform_mesh(m, gs_.ctm);
      if (!m.normals.empty()) orient_faces_to_normals(m);
      else if (gs_.ctm.flips_handedness()) flip_mesh_normals(m);
      m.name = fmt::format("{} (instance of '{}' at {})", src.name, d.strings[0], d.loc.str());
      scene_.meshes.push_back(std::move(m));
    }
    instanced_triangles_ += it->second.size();
  }

  struct Saved {
    GraphicsState state;
    bool transform_only;
  };

  LoaderContext& ctx_;
  Scene& scene_;
  GraphicsState gs_;
  std::vector<Saved> stack_;
  std::map<std::string, Transform> named_frames_;
  std::map<std::string, int> named_materials_;
  std::map<std::string, std::vector<TriangleMesh>> objects_;
  bool in_object_ = false, camera_seen_ = false, active_end_only_ = false;
  std::string object_name_;
  int default_material_ = -1;
  size_t instanced_triangles_ = 0;
};

}  // namespace
}  // namespace pbrt

Scene load_pbrt(const std::string& path, const LoadOptions& opts) {
  Scene scene;
  scene.source = path;
  // pbrt-v4's defaults: film 1280 x 720 with a gaussian filter (radius 1.5), 16 samples.
  scene.film.width = 1280;
  scene.film.height = 720;
  scene.film.filter = FilterKind::Gaussian;
  scene.film.filter_radius = 1.5f;
  scene.film.gaussian_stddev = 0.5f;
  scene.spp = 16;
  scene.integrator = IntegratorDesc{std::string("volpath"), {{"max_depth", "6"}}};  // maxdepth 5
  for (const auto& [name, value] : opts.defines)
    scene.warnings.add("{}: the define {}={} is ignored (a pbrt scene has no $parameters)", path, name, value);
  pbrt::LoaderContext ctx{scene, std::filesystem::path(path).parent_path().string(), {}, {}};
  pbrt::SceneBuilder builder(ctx);
  pbrt::parse_pbrt_file(path, [&](pbrt::Directive& d) { builder.handle(d); });
  builder.finish(path);
  return scene;
}

}  // namespace ml
