// pbrt-v4 materials and textures -> scene/bsdfs.h and scene/texture.h (pbrt-v4
// src/pbrt/materials.cpp, textures.cpp; parameter names and defaults as there).
//   diffuse      reflectance (0.5)                          -> twosided diffuse
//   conductor    eta, k (metal-Cu), reflectance, roughness / uroughness, vroughness (0),
//                remaproughness (true: alpha = sqrt(roughness)) -> twosided (rough) conductor, GGX
//   dielectric   eta (1.5; a number or a named glass), roughness -> dielectric (smooth only)
//   thindielectric eta                                      -> thin dielectric
//   coateddiffuse reflectance, roughness, eta (1.5)         -> twosided (rough) plastic, warned:
//                pbrt's stochastic layering becomes Mitsuba's plastic with its nonlinear term
// Textures: imagemap (filename, encoding, uscale/vscale/udelta/vdelta, invert, scale),
// checkerboard (tex1, tex2, uscale, vscale, udelta, vdelta), constant (value).
#include <cmath>
#include <filesystem>

#include "io/mitsuba_xml_build.h"  // lookup_conductor
#include "io/pbrt_build.h"
#include "scene/bsdfs.h"

namespace ml::pbrt {

namespace {

// A colour parameter that may also name a texture. Absent: `def`.
TextureRef colour_texture(LoaderContext& ctx, ParamList& p, const std::string& name, RGB def) {
  if (std::optional<std::string> tex = p.get_texture_name(name)) {
    auto it = ctx.textures.spectrum.find(*tex);
    if (it != ctx.textures.spectrum.end()) return it->second;
    it = ctx.textures.scalar.find(*tex);
    if (it != ctx.textures.scalar.end()) return it->second;
    p.fail_param(*p.find(name), fmt::format("no texture named '{}' is defined before this line", *tex));
  }
  if (const Param* q = p.find(name); q && (q->type == "float")) return constant_texture(RGB(p.get_float(name, 0.f)));
  return constant_texture(p.get_rgb(name, ctx.warnings()).value_or(def));
}

// A scalar parameter that may name a texture; a texture gives its mean, with a warning.
float scalar_value(LoaderContext& ctx, ParamList& p, const std::string& name, float def) {
  if (std::optional<std::string> tex = p.get_texture_name(name)) {
    const TextureRef* found = nullptr;
    if (auto it = ctx.textures.scalar.find(*tex); it != ctx.textures.scalar.end()) found = &it->second;
    else if (auto jt = ctx.textures.spectrum.find(*tex); jt != ctx.textures.spectrum.end()) found = &jt->second;
    if (!found) p.fail_param(*p.find(name), fmt::format("no texture named '{}' is defined before this line", *tex));
    ctx.warnings().add("{}: {}: the texture '{}' for {} is replaced by its mean", p.find(name)->loc.str(), p.context(),
                       *tex, name);
    return (*found)->mean().luminance();
  }
  return p.get_float(name, def);
}

// pbrt-v3's TrowbridgeReitzDistribution::RoughnessToAlpha (a fit in log roughness).
float v3_roughness_to_alpha(float r) {
  float x = std::log(std::max(r, 1e-3f));
  return 1.62142f + 0.819955f * x + 0.1734f * x * x + 0.0171201f * x * x * x + 0.000640711f * x * x * x * x;
}

// pbrt-v4's roughness parameters -> GGX alphas; false when the surface is smooth. `v3`: the
// pbrt-v3 material of the same name, whose remapping differs.
bool read_roughness(LoaderContext& ctx, ParamList& p, float* au, float* av, bool v3 = false) {
  float r = scalar_value(ctx, p, "roughness", 0.f);
  float u = p.has("uroughness") ? scalar_value(ctx, p, "uroughness", r) : r;
  float v = p.has("vroughness") ? scalar_value(ctx, p, "vroughness", r) : r;
  if (u < 0.f || v < 0.f) p.fail("roughness must be >= 0");
  if (p.get_bool("remaproughness", true)) {  // TrowbridgeReitzDistribution::RoughnessToAlpha
    u = v3 ? v3_roughness_to_alpha(u) : std::sqrt(u);
    v = v3 ? v3_roughness_to_alpha(v) : std::sqrt(v);
  }
  *au = u;
  *av = v;
  return std::max(u, v) >= 1e-3f;  // pbrt-v4's EffectivelySmooth()
}

float read_eta(LoaderContext& ctx, ParamList& p, float def) {
  const Param* e = p.find("eta");
  if (!e) return def;
  float eta;
  if (e->type == "spectrum" && e->strings.size() == 1 && named_glass_ior(e->strings[0])) {
    eta = *named_glass_ior(e->strings[0]);
    p.use("eta");
    ctx.warnings().add("{}: {}: the dispersive glass '{}' is rendered with its index at 587.6 nm, {}", e->loc.str(),
                       p.context(), e->strings[0], eta);
  } else if (e->type == "spectrum" || e->type == "rgb") {
    RGB c = *p.get_rgb("eta", ctx.warnings());
    eta = c.luminance();
    if (c.r != c.g || c.g != c.b)
      ctx.warnings().add("{}: {}: a wavelength-dependent eta is rendered with its mean {}", e->loc.str(), p.context(), eta);
  } else {
    eta = p.get_float("eta", def);
  }
  if (!(eta > 0.f)) p.fail_param(*e, fmt::format("eta {} must be positive", eta));
  return eta;
}

BSDFRef conductor(LoaderContext& ctx, ParamList& p, bool v3) {
  RGB eta, k;
  TextureRef specular = constant_texture(RGB(1.f));
  if (p.has("reflectance")) {
    if (p.has("eta") || p.has("k")) p.fail("give either reflectance or eta and k, not both");
    // pbrt-v4 derives eta and k from the reflectance (Schlick-like); a mirror scaled by it is
    // the closest of ours at normal incidence.
    specular = colour_texture(ctx, p, "reflectance", RGB(1.f));
    mitsuba::lookup_conductor("none", &eta, &k);
    ctx.warnings().add("{}: {}: a conductor given by its reflectance is rendered as a mirror times it (no Fresnel "
                       "tint toward grazing angles)", p.loc().str(), p.context());
  } else {
    mitsuba::lookup_conductor("Cu", &eta, &k);  // pbrt-v4's default: metal-Cu-eta / metal-Cu-k
    if (std::optional<RGB> e = p.get_rgb("eta", ctx.warnings())) eta = *e;
    if (std::optional<RGB> kk = p.get_rgb("k", ctx.warnings())) k = *kk;
  }
  float au, av;
  if (!read_roughness(ctx, p, &au, &av, v3)) return make_twosided(make_conductor(eta, k, specular));
  return make_twosided(make_rough_conductor(MicrofacetType::GGX, au, av, eta, k, specular));
}

BSDFRef coated_diffuse(LoaderContext& ctx, ParamList& p) {
  TextureRef kd = colour_texture(ctx, p, "reflectance", RGB(0.5f));
  float eta = read_eta(ctx, p, 1.5f);
  float au, av;
  bool rough = read_roughness(ctx, p, &au, &av);
  for (const char* n : {"thickness", "albedo", "g", "maxdepth", "nsamples"})
    if (p.has(n)) p.ignore(n);
  ctx.warnings().add("{}: {}: pbrt's coateddiffuse (a stochastically evaluated layer) is approximated by a {}plastic "
                     "with the same reflectance, eta and roughness; its thickness, albedo and g are not used",
                     p.loc().str(), p.context(), rough ? "rough " : "");
  TextureRef ks = constant_texture(RGB(1.f));
  if (!rough) return make_twosided(make_plastic(eta, 1.f, kd, ks, true));
  return make_twosided(make_rough_plastic(MicrofacetType::GGX, 0.5f * (au + av), eta, 1.f, kd, ks, true));
}

// The image a texture names; when it is missing but the same name with another image extension
// exists (scenes shipped with JPEG copies of their TGA textures), that one, with a warning.
std::string existing_image(LoaderContext& ctx, ParamList& p, const Param& at, const std::string& filename) {
  std::filesystem::path path = std::filesystem::path(filename).is_absolute() ? std::filesystem::path(filename)
                                                                             : std::filesystem::path(ctx.main_dir) / filename;
  if (!std::filesystem::exists(path)) {
    for (const char* ext : {".png", ".jpg", ".jpeg", ".tga", ".exr", ".hdr", ".pfm"}) {
      std::filesystem::path other = path;
      other.replace_extension(ext);
      if (other != path && std::filesystem::is_regular_file(other)) {
        ctx.warnings().add("{}: {}: '{}' not found; using '{}' (the same name, another format)", at.loc.str(), p.context(),
                           path.string(), other.filename().string());
        return other.string();
      }
    }
  }
  return ctx.resolve_file(p, at, filename);
}

}  // namespace

BSDFRef build_material(LoaderContext& ctx, const std::string& type, ParamList& p) {
  p.ignore("normalmap");  // warned below when given
  if (const Param* nm = p.find("normalmap"))
    ctx.warnings().add("{}: {}: normal maps are not supported; ignored", nm->loc.str(), p.context());
  if (const Param* d = p.find("displacement")) {
    p.ignore("displacement");
    ctx.warnings().add("{}: {}: bump mapping (displacement) is not supported; ignored", d->loc.str(), p.context());
  }
  BSDFRef b;
  try {
    if (type == "diffuse") {
      b = make_twosided(make_diffuse(colour_texture(ctx, p, "reflectance", RGB(0.5f))));
    } else if (type == "matte") {  // pbrt-v3: Kd, sigma (Oren-Nayar)
      if (p.has("sigma") && p.get_float("sigma", 0.f) != 0.f)
        ctx.warnings().add("{}: {}: Oren-Nayar roughness (sigma) is not supported; rendered Lambertian",
                           p.find("sigma")->loc.str(), p.context());
      b = make_twosided(make_diffuse(colour_texture(ctx, p, "Kd", RGB(0.5f))));
    } else if (type == "conductor" || type == "metal") {  // metal: pbrt-v3's name
      b = conductor(ctx, p, type == "metal");
    } else if (type == "dielectric" || type == "thindielectric" || type == "glass") {
      if (type == "glass" && p.has("index") && !p.has("eta")) {  // pbrt-v3: "float index"
        float eta = p.get_float("index", 1.5f);
        if (!(eta > 0.f)) p.fail(fmt::format("index {} must be positive", eta));
        p.ignore("remaproughness");
        for (const char* n : {"Kr", "Kt"})
          if (p.has(n) && colour_texture(ctx, p, n, RGB(1.f))->mean() != RGB(1.f))
            ctx.warnings().add("{}: {}: {} other than 1 is not supported; using 1", p.loc().str(), p.context(), n);
        TextureRef one = constant_texture(RGB(1.f));
        b = make_dielectric(eta, 1.f, one, one);
        p.report_unused(ctx.warnings());
        return b;
      }
      float eta = read_eta(ctx, p, 1.5f);
      float au, av;
      if (read_roughness(ctx, p, &au, &av))
        ctx.warnings().add("{}: {}: rough dielectrics are not supported; rendered smooth", p.loc().str(), p.context());
      TextureRef one = constant_texture(RGB(1.f));
      b = type == "dielectric" ? make_dielectric(eta, 1.f, one, one) : make_thin_dielectric(eta, 1.f, one, one);
    } else if (type == "coateddiffuse") {
      b = coated_diffuse(ctx, p);
    } else if (type == "" || type == "none" || type == "interface") {
      ctx.warnings().add("{}: {}: material '{}' (no surface) is not supported; using a grey diffuse", p.loc().str(),
                         p.context(), type);
      p.ignore_all();
      b = make_twosided(make_diffuse(constant_texture(RGB(0.5f))));
    } else {
      ctx.warnings().add("{}: {}: material type '{}' is not supported; using a grey diffuse (reflectance 0.5)",
                         p.loc().str(), p.context(), type);
      p.ignore_all();
      b = make_twosided(make_diffuse(constant_texture(RGB(0.5f))));
    }
  } catch (const Error& e) {
    std::string what = e.what();
    if (what.rfind(p.loc().file ? *p.loc().file : std::string(), 0) == 0) throw;  // already located
    p.fail(what);
  }
  p.report_unused(ctx.warnings());
  return b;
}

void build_texture(LoaderContext& ctx, const Directive& d, ParamList& p) {
  const std::string& name = d.strings[0];
  const std::string& kind = d.strings[1];
  const std::string& cls = d.strings[2];
  if (kind != "spectrum" && kind != "float" && kind != "color")
    p.fail(fmt::format("texture type '{}' must be spectrum or float", kind));
  bool scalar = kind == "float";
  // pbrt-v4's (u, v) mapping: s = su u + du, t = sv v + dv.
  auto uv_map = [&](float factor) {
    std::string mapping = p.get_string("mapping", "uv");
    if (mapping != "uv")
      ctx.warnings().add("{}: {}: texture mapping '{}' is not supported; using uv", p.loc().str(), p.context(), mapping);
    float su = p.get_float("uscale", 1.f), sv = p.get_float("vscale", 1.f);
    float du = p.get_float("udelta", 0.f), dv = p.get_float("vdelta", 0.f);
    return Transform::scale(Vec3(factor, factor, 1.f)) * Transform::translate(Vec3(du, dv, 0.f)) *
           Transform::scale(Vec3(su, sv, 1.f));
  };
  auto value = [&](const std::string& n, RGB def) {
    if (scalar) return RGB(p.get_float(n, def.r));
    return p.get_rgb(n, ctx.warnings()).value_or(def);
  };
  TextureRef t;
  if (cls == "imagemap") {
    const Param* fp = p.find("filename");
    std::string filename = p.get_string("filename", "");
    if (filename.empty()) p.fail("an imagemap needs a filename");
    std::string path = existing_image(ctx, p, *fp, filename);
    std::string ext = std::filesystem::path(path).extension().string();
    bool is_float = ext == ".exr" || ext == ".pfm" || ext == ".hdr";
    std::string encoding = p.get_string("encoding", is_float ? "linear" : "sRGB");
    if (encoding != "sRGB" && encoding != "linear")
      ctx.warnings().add("{}: {}: encoding '{}' is not supported; decoding as sRGB", p.loc().str(), p.context(), encoding);
    std::string filter = p.get_string("filter", "bilinear");
    BitmapTexture::Filter f = filter == "point" ? BitmapTexture::Filter::Nearest : BitmapTexture::Filter::Bilinear;
    if (filter != "point" && filter != "bilinear")
      ctx.warnings().add("{}: {}: filter '{}' (mip-mapped) is not supported; using bilinear", p.loc().str(), p.context(),
                         filter);
    std::string wrap = p.get_string("wrap", "repeat");
    if (wrap != "repeat")
      ctx.warnings().add("{}: {}: wrap '{}' is not supported; using repeat", p.loc().str(), p.context(), wrap);
    p.ignore("maxanisotropy");
    float scale = p.get_float("scale", 1.f);
    bool invert = p.get_bool("invert", false);
    Transform to_uv = uv_map(1.f);
    std::shared_ptr<const Image> img = ctx.image(p, *fp, path, encoding != "linear");
    std::vector<RGB> texels = img->pixels;
    if (scale != 1.f || invert || scalar)
      for (RGB& c : texels) {
        c = c * scale;
        if (invert) c = RGB(std::max(0.f, 1.f - c.r), std::max(0.f, 1.f - c.g), std::max(0.f, 1.f - c.b));
        if (scalar) c = RGB(c.luminance());
      }
    try {
      t = std::make_shared<BitmapTexture>(filename, img->width, img->height, std::move(texels), f, to_uv);
    } catch (const Error& e) {
      p.fail(e.what());
    }
  } else if (cls == "checkerboard") {
    if (p.get_int("dimension", 2) != 2) p.fail("only 2D checkerboards are supported");
    RGB c1 = value("tex1", RGB(1.f)), c2 = value("tex2", RGB(0.f));
    // pbrt: tex1 where floor(s) + floor(t) is even; ours (Mitsuba's) has color0 where
    // (frac(u') > 1/2) == (frac(v') > 1/2), so u' = s / 2, v' = t / 2.
    t = std::make_shared<CheckerboardTexture>(c1, c2, uv_map(0.5f));
  } else if (cls == "constant") {
    t = constant_texture(value("value", RGB(1.f)));
  } else {
    ctx.warnings().add("{}: {}: texture class '{}' is not supported; using a constant 0.5", p.loc().str(), p.context(),
                       cls);
    p.ignore_all();
    t = constant_texture(RGB(0.5f));
  }
  p.report_unused(ctx.warnings());
  (scalar ? ctx.textures.scalar : ctx.textures.spectrum)[name] = std::move(t);
}

}  // namespace ml::pbrt
