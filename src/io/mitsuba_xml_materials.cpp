// Mitsuba <bsdf> and <texture> elements -> scene/bsdfs.h and scene/texture.h objects.
// Parameter names and defaults are Mitsuba 3's plugins (mitsuba3 src/bsdfs/*.cpp,
// src/textures/*.cpp); where Mitsuba 0.6 differs (conductor material Cu, phong, <srgb>,
// uscale/vscale/uoffset/voffset, filterType, gamma) the 0.6 meaning is kept for 0.6 scenes.
//
// uv convention. Mitsuba's texture space has v = 0 at the TOP row of an image: its OBJ reader
// flips v by default (flip_tex_coords, "for consistency with Mitsuba 1"), its PLY reader and its
// analytic shapes do not. Ours (scene/texture.h) has v = 0 at the bottom row, as OBJ files do.
// The loader therefore stores uvs in our convention (mitsuba_xml.cpp flips PLY and analytic uvs)
// and conjugates every to_uv with F(u, v) = (u, 1 - v): a bitmap samples at F(M(F(uv))) and a
// checkerboard, whose pattern Mitsuba defines in its own uv space, at M(F(uv)).
#include <cmath>
#include <string>

#include "io/mitsuba_xml_build.h"
#include "scene/bsdfs.h"

namespace ml::mitsuba {

namespace {

// F: our uv <-> Mitsuba's uv (its own inverse).
Transform flip_v() { return Transform::translate(Vec3(0.f, 1.f, 0.f)) * Transform::scale(Vec3(1.f, -1.f, 1.f)); }

// Mitsuba's to_uv, with the 0.6 parameters folded in the way Mitsuba 3 upgrades them
// (translate by the offsets, then scale).
Transform mitsuba_to_uv(Props& p) {
  Transform m = p.get_transform("to_uv");
  if (p.has("uoffset") || p.has("voffset") || p.has("uscale") || p.has("vscale")) {
    Vec3 off(p.get_float("uoffset", 0.f), p.get_float("voffset", 0.f), 0.f);
    Vec3 sc(p.get_float("uscale", 1.f), p.get_float("vscale", 1.f), 1.f);
    if (sc.x == 0.f || sc.y == 0.f) fail_at(p.node(), "uscale/vscale must not be zero");
    m = Transform::scale(sc) * Transform::translate(off) * m;
  }
  return m;
}

TextureRef build_bitmap(BuildContext& ctx, Props& p) {
  const XmlNode& node = p.node();
  std::string filename = p.get_string("filename", "");
  if (filename.empty()) fail_at(node, "a bitmap texture needs a filename");
  std::string path = ctx.resolve_file(node, filename);
  bool raw = p.get_bool("raw", false);
  if (p.has("gamma")) {  // Mitsuba 0.6: -1 = sRGB (the default), 1 = linear
    float g = p.get_float("gamma", -1.f);
    if (g == 1.f) raw = true;
    else if (g != -1.f)
      ctx.warn(*p.param("gamma"), "bitmap gamma {} is not supported; decoding as sRGB", g);
  }
  BitmapTexture::Filter filter = BitmapTexture::Filter::Bilinear;
  std::string ft = p.get_string("filter_type", "bilinear");
  if (ft == "nearest") {
    filter = BitmapTexture::Filter::Nearest;
  } else if (ft == "ewa" || ft == "trilinear") {
    // Mitsuba 0.6's mip-mapped filters; without mip maps bilinear is the closest.
    ctx.warn(*p.param("filter_type"), "bitmap filter '{}' (mip-mapped) is not supported; using bilinear", ft);
  } else if (ft != "bilinear") {
    p.fail_param("filter_type", fmt::format("unknown filter_type '{}' (expected bilinear or nearest)", ft));
  }
  for (const char* w : {"wrap_mode", "wrap_mode_u", "wrap_mode_v"}) {
    std::string mode = p.get_string(w, "repeat");
    if (mode != "repeat") ctx.warn(*p.param(w), "bitmap {} '{}' is not supported; using repeat", w, mode);
  }
  p.ignore("max_anisotropy");  // 0.6 EWA filter setting
  p.ignore("cache");           // 0.6 mip-map cache file
  Transform to_uv = mitsuba_to_uv(p);
  Transform ours = to_uv.is_identity() ? Transform() : flip_v() * to_uv * flip_v();
  std::shared_ptr<const Image> img = ctx.image(node, path, raw);
  try {
    return std::make_shared<BitmapTexture>(filename, img->width, img->height, img->pixels, filter, ours);
  } catch (const LocatedError&) {
    throw;
  } catch (const Error& e) {
    fail_at(node, e.what());
  }
}

TextureRef build_checkerboard(Props& p) {
  RGB c0 = p.get_rgb("color0", RGB(0.4f)), c1 = p.get_rgb("color1", RGB(0.2f));  // Mitsuba's defaults
  return std::make_shared<CheckerboardTexture>(c0, c1, mitsuba_to_uv(p) * flip_v());
}

// alpha, or alpha_u and alpha_v (anisotropic); must be positive.
void read_alpha(Props& p, float* au, float* av) {
  if (p.has("alpha_u") || p.has("alpha_v")) {
    if (!p.has("alpha_u") || !p.has("alpha_v"))
      p.fail_param(p.has("alpha_u") ? "alpha_u" : "alpha_v", "give both alpha_u and alpha_v");
    if (p.has("alpha")) p.fail_param("alpha", "give either alpha or alpha_u/alpha_v, not both");
    *au = p.get_float("alpha_u", 0.1f);
    *av = p.get_float("alpha_v", 0.1f);
  } else {
    *au = *av = p.get_float("alpha", 0.1f);
  }
  for (auto [name, v] : {std::pair{"alpha_u", *au}, std::pair{"alpha_v", *av}})
    if (!(v > 0.f))
      p.fail_param(p.has("alpha") ? "alpha" : name, fmt::format("roughness alpha = {} must be > 0", v));
}

MicrofacetType read_distribution(BuildContext& ctx, Props& p) {
  std::string d = p.get_string("distribution", "beckmann");
  if (d == "beckmann") return MicrofacetType::Beckmann;
  if (d == "ggx") return MicrofacetType::GGX;
  if (d == "phong" || d == "as")  // Mitsuba 0.6 only
    ctx.warn(*p.param("distribution"), "{}: microfacet distribution '{}' is not supported; using beckmann",
             p.node().describe(), d);
  else
    p.fail_param("distribution", fmt::format("unknown microfacet distribution '{}' (expected beckmann or ggx)", d));
  return MicrofacetType::Beckmann;
}

void read_conductor_ior(BuildContext& ctx, Props& p, RGB* eta, RGB* k) {
  // Mitsuba 3 defaults to "none" (a perfect mirror), Mitsuba 0.6 to copper.
  std::string def = ctx.legacy() ? "Cu" : "none";
  if (p.has("eta") || p.has("k")) {
    if (p.has("material") && p.get_string("material", def) != "none")
      p.fail_param("material", "give either material or eta/k, not both");
    *eta = p.get_rgb("eta", RGB(0.f));
    *k = p.get_rgb("k", RGB(1.f));
  } else {
    std::string m = p.get_string("material", def);
    if (!lookup_conductor(m, eta, k))
      p.fail_param("material",
                   fmt::format("unknown conductor material '{}' (known: none, Ag, Al, Au, Cr, Cu, Hg, Ni, W, ...; "
                               "or give eta and k)",
                               m));
  }
  if (!eta->is_finite() || !k->is_finite() || eta->has_negative() || k->has_negative())
    fail_at(p.node(), fmt::format("conductor eta ({}, {}, {}) and k ({}, {}, {}) must be finite and >= 0", eta->r,
                                  eta->g, eta->b, k->r, k->g, k->b));
}

void check_unit(Props& p, const char* name, float v) {
  if (!(v >= 0.f && v <= 1.f)) p.fail_param(name, fmt::format("'{}' = {} must be in [0, 1]", name, v));
}

BSDFRef default_diffuse() { return make_diffuse(constant_texture(RGB(0.5f))); }

BSDFRef build_principled(BuildContext& ctx, Props& p) {
  TextureRef base = p.get_texture("base_color", RGB(0.5f));
  float metallic = p.get_float("metallic", 0.f), roughness = p.get_float("roughness", 0.5f);
  float specular = p.get_float("specular", 0.5f);
  check_unit(p, "metallic", metallic);
  check_unit(p, "roughness", roughness);
  if (!(specular >= 0.f)) p.fail_param("specular", fmt::format("specular = {} must be >= 0", specular));
  // The lobes of Mitsuba's principled that make_principled leaves out: a warning only where the
  // value given actually switches one on (0 = off is what most exported scenes write).
  float sheen = p.get_float("sheen", 0.f), clearcoat = p.get_float("clearcoat", 0.f);
  for (const char* name : {"spec_trans", "anisotropic", "sheen", "clearcoat", "spec_tint", "flatness", "diff_trans"}) {
    if (!p.has(name)) continue;
    float v = p.get_float(name, 0.f);
    if (v != 0.f) ctx.warn(*p.param(name), "principled '{}' = {} is not supported; ignored", name, v);
  }
  if (p.has("sheen_tint")) {
    float v = p.get_float("sheen_tint", 0.f);
    if (sheen != 0.f) ctx.warn(*p.param("sheen_tint"), "principled 'sheen_tint' = {} is not supported; ignored", v);
  }
  if (p.has("clearcoat_gloss")) {
    float v = p.get_float("clearcoat_gloss", 0.f);
    if (clearcoat != 0.f)
      ctx.warn(*p.param("clearcoat_gloss"), "principled 'clearcoat_gloss' = {} is not supported; ignored", v);
  }
  if (p.has("eta")) {
    float v = p.get_float("eta", 1.5f);
    ctx.warn(*p.param("eta"), "principled 'eta' = {} is not supported; the specular reflectance comes from 'specular'",
             v);
  }
  // Sampling rates change only the variance, not the BSDF.
  for (const char* name : {"diffuse_reflectance_sampling_rate", "main_specular_sampling_rate",
                           "clearcoat_sampling_rate", "specular_sampling_rate"})
    p.ignore(name);
  return make_principled(base, metallic, roughness, specular);
}

BSDFRef build_bsdf_uncached(BuildContext& ctx, const XmlNode& node, Props& p) {
  const std::string& type = p.type();
  if (type.empty()) fail_at(node, "a <bsdf> needs a type attribute");
  if (type == "diffuse") {
    // Mitsuba 3's upgrade of 0.x scenes renames diffuse's diffuse_reflectance to reflectance.
    if (ctx.legacy() && p.has("diffuse_reflectance") && !p.has("reflectance"))
      return make_diffuse(p.get_texture("diffuse_reflectance", RGB(0.5f)));
    return make_diffuse(p.get_texture("reflectance", RGB(0.5f)));
  }
  if (type == "twosided") {
    std::vector<const XmlNode*> inner = p.nested("bsdf");
    if (inner.empty()) {
      ctx.warn(node, "{} has no nested bsdf; using diffuse 0.5 on both sides", node.describe());
      return make_twosided(default_diffuse());
    }
    if (inner.size() > 1)
      ctx.warn(*inner[1], "{}: a different bsdf for the back side is not supported; both sides use {}",
               node.describe(), inner[0]->describe());
    return make_twosided(build_bsdf(ctx, *inner[0]));
  }
  if (type == "phong") {  // Mitsuba 0.6's modified Phong (defaults from its phong.cpp)
    float exponent = p.get_float("exponent", 30.f);
    if (!(exponent >= 0.f)) p.fail_param("exponent", fmt::format("exponent = {} must be >= 0", exponent));
    TextureRef ks = p.get_texture("specular_reflectance", RGB(0.2f));
    TextureRef kd = p.get_texture("diffuse_reflectance", RGB(0.5f));
    return make_phong(kd, ks, exponent);
  }
  if (type == "conductor" || type == "roughconductor") {
    RGB eta, k;
    read_conductor_ior(ctx, p, &eta, &k);
    TextureRef spec = p.get_texture("specular_reflectance", RGB(1.f));
    if (type == "conductor") return make_conductor(eta, k, spec);
    MicrofacetType dist = read_distribution(ctx, p);
    float au, av;
    read_alpha(p, &au, &av);
    p.ignore("sample_visible");  // a sampling choice: changes the variance, not the BSDF
    return make_rough_conductor(dist, au, av, eta, k, spec);
  }
  if (type == "plastic" || type == "roughplastic") {
    float int_ior = p.get_ior("int_ior", "polypropylene"), ext_ior = p.get_ior("ext_ior", "air");
    TextureRef kd = p.get_texture("diffuse_reflectance", RGB(0.5f));
    TextureRef ks = p.get_texture("specular_reflectance", RGB(1.f));
    bool nonlinear = p.get_bool("nonlinear", false);
    if (type == "plastic") return make_plastic(int_ior, ext_ior, kd, ks, nonlinear);
    MicrofacetType dist = read_distribution(ctx, p);
    float au, av;
    read_alpha(p, &au, &av);
    if (au != av) ctx.warn(node, "{}: anisotropic roughness is not supported for plastic; using alpha_u", node.describe());
    p.ignore("sample_visible");
    return make_rough_plastic(dist, au, int_ior, ext_ior, kd, ks, nonlinear);
  }
  if (type == "dielectric" || type == "thindielectric" || type == "roughdielectric") {
    float int_ior = p.get_ior("int_ior", "bk7"), ext_ior = p.get_ior("ext_ior", "air");
    TextureRef r = p.get_texture("specular_reflectance", RGB(1.f));
    TextureRef t = p.get_texture("specular_transmittance", RGB(1.f));
    if (type == "thindielectric") return make_thin_dielectric(int_ior, ext_ior, r, t);
    if (type == "roughdielectric") {
      // Rough glass is not in the core; smooth glass with the same IORs is the closest.
      for (const char* name : {"alpha", "alpha_u", "alpha_v", "distribution", "sample_visible"}) p.ignore(name);
      ctx.warn(node, "{}: rough dielectrics are not supported; using a smooth dielectric with the same IORs",
               node.describe());
    }
    return make_dielectric(int_ior, ext_ior, r, t);
  }
  if (type == "principled") return build_principled(ctx, p);
  // A shape with a null bsdf is an index-matched boundary (mitsuba_xml.cpp); elsewhere (inside
  // another bsdf) nothing represents "no surface", and Mitsuba's default stands in.
  if (type == "null") return default_diffuse();

  // Unsupported (mask, bumpmap, normalmap, blendbsdf, coating, ...): the nested bsdf if there is one.
  std::vector<const XmlNode*> inner = p.nested("bsdf");
  p.ignore_all();
  if (!inner.empty()) {
    ctx.warn(node, "{}: bsdf type '{}' is not supported; using its nested {}", node.describe(), type,
             inner[0]->describe());
    return build_bsdf(ctx, *inner[0]);
  }
  ctx.warn(node, "{}: bsdf type '{}' is not supported; using diffuse 0.5 (Mitsuba's default)", node.describe(), type);
  return default_diffuse();
}

}  // namespace

TextureRef build_texture(BuildContext& ctx, const XmlNode& node) {
  auto it = ctx.textures.find(&node);
  if (it != ctx.textures.end()) return it->second;
  if (!ctx.in_progress.insert(&node).second) fail_at(node, "the texture refers to itself (a <ref> cycle)");
  Props p(ctx, node);
  TextureRef t;
  if (p.type() == "bitmap") {
    t = build_bitmap(ctx, p);
  } else if (p.type() == "checkerboard") {
    t = build_checkerboard(p);
  } else {
    ctx.warn(node, "{}: texture type '{}' is not supported; the parameter keeps its default", node.describe(),
             p.type());
    p.ignore_all();
  }
  p.report_unused();
  ctx.in_progress.erase(&node);
  ctx.textures[&node] = t;
  return t;
}

BSDFRef build_bsdf(BuildContext& ctx, const XmlNode& node) {
  auto it = ctx.bsdfs.find(&node);
  if (it != ctx.bsdfs.end()) return it->second;
  if (!ctx.in_progress.insert(&node).second) fail_at(node, "the bsdf contains itself (a <ref> cycle)");
  Props p(ctx, node);
  BSDFRef b;
  try {
    b = build_bsdf_uncached(ctx, node, p);
  } catch (const LocatedError&) {
    throw;
  } catch (const Error& e) {
    fail_at(node, e.what());  // a constructor's own check (make_* validate their parameters)
  }
  p.report_unused();
  ctx.in_progress.erase(&node);
  ctx.bsdfs[&node] = b;
  return b;
}

}  // namespace ml::mitsuba
