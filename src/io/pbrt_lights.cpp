// pbrt-v4 lights (pbrt-v4 src/pbrt/lights.cpp): LightSource point, spot, distant, infinite
// (constant radiance) and AreaLightSource diffuse. pbrt-v4 divides each emission spectrum by
// its luminance ("scale so that radiance is equivalent to 1 nit") except RGB values, whose
// illuminant is the colour space's white: an "rgb L" is therefore used as it is, a blackbody
// has luminance 1 (pbrt_params.cpp), and "scale" multiplies both. "power" rescales to that
// power (W; for an area light, per shape: power / (pi A luminance(L)), twice A when two-sided).
#include <cmath>

#include "io/pbrt_build.h"
#include "scene/lights.h"

namespace ml::pbrt {

namespace {

RGB emission(LoaderContext& ctx, ParamList& p, const char* name) {
  RGB v = p.get_rgb(name, ctx.warnings()).value_or(RGB(1.f));  // default: the illuminant, white
  if (v.has_negative()) p.fail(fmt::format("\"{}\" ({}, {}, {}) must not be negative", name, v.r, v.g, v.b));
  float scale = p.get_float("scale", 1.f);
  if (!(scale >= 0.f)) p.fail(fmt::format("scale {} must be >= 0", scale));
  return v * scale;
}

Vec3 point_param(ParamList& p, const char* name, Vec3 def) {
  std::vector<Vec3> v = p.get_vec3s(name);
  if (v.empty()) return def;
  if (v.size() != 1) p.fail_param(*p.find(name), "expected one point");
  return v[0];
}

template <typename F>
LightPtr make_at(ParamList& p, F&& make) {
  try {
    return make();
  } catch (const Error& e) {
    p.fail(e.what());
  }
}

}  // namespace

AreaLightDesc read_area_light(LoaderContext& ctx, const Directive& d, ParamList& p) {
  AreaLightDesc a;
  a.loc = d.loc;
  if (d.strings[0] != "diffuse") {
    ctx.warnings().add("{}: {}: area light type '{}' is not supported; using diffuse", p.loc().str(), p.context(),
                       d.strings[0]);
  }
  a.radiance = emission(ctx, p, "L");
  a.twosided = p.get_bool("twosided", false);
  a.power = p.get_float("power", -1.f);
  if (const Param* f = p.find("filename")) {
    ctx.warnings().add("{}: {}: image area lights are not supported; emitting L", f->loc.str(), p.context());
    p.ignore("filename");
  }
  if (a.twosided)
    ctx.warnings().add("{}: {}: two-sided area lights are not supported; emitting on the front side only",
                       p.loc().str(), p.context());
  p.report_unused(ctx.warnings());
  return a;
}

void build_light(LoaderContext& ctx, const std::string& type, ParamList& p, const Transform& world_from_light) {
  LightPtr light;
  if (type == "point") {
    RGB I = emission(ctx, p, "I");
    Vec3 from = world_from_light.point(point_param(p, "from", Vec3(0.f)));
    float power = p.get_float("power", -1.f);
    if (power > 0.f && I.luminance() > 0.f) I = I * (power / (4.f * kPi * I.luminance()));
    light = make_at(p, [&] { return make_point_light(from, I); });
  } else if (type == "spot") {
    RGB I = emission(ctx, p, "I");
    Vec3 from = point_param(p, "from", Vec3(0.f)), to = point_param(p, "to", Vec3(0, 0, 1));
    float cone = p.get_float("coneangle", 30.f), delta = p.get_float("conedelta", 5.f);
    if (!(cone > 0.f && cone <= 180.f)) p.fail(fmt::format("coneangle {} must be in (0, 180]", cone));
    float power = p.get_float("power", -1.f);
    if (power > 0.f && I.luminance() > 0.f) {  // pbrt-v4: the cone's solid angle with half the falloff band
      float cos_start = std::cos((cone - delta) * kPi / 180.f), cos_end = std::cos(cone * kPi / 180.f);
      I = I * (power / (2.f * kPi * (1.f - 0.5f * (cos_start + cos_end)) * I.luminance()));
    }
    Vec3 dir = to - from;
    if (!(length(dir) > 0.f)) p.fail("spot light: from and to coincide");
    Vec3 up = std::abs(normalize(dir).y) < 0.9f ? Vec3(0, 1, 0) : Vec3(1, 0, 0);
    Transform frame = world_from_light * Transform::lookat(from, to, up);
    ctx.warnings().add("{}: {}: pbrt's smoothstep falloff over conedelta is approximated by Mitsuba's spot falloff",
                       p.loc().str(), p.context());
    light = make_at(p, [&] { return make_spot_light(frame, I, cone, std::max(0.f, cone - delta)); });
  } else if (type == "distant") {
    RGB L = emission(ctx, p, "L");
    Vec3 from = point_param(p, "from", Vec3(0.f)), to = point_param(p, "to", Vec3(0, 0, 1));
    Vec3 dir = world_from_light.vector(to - from);
    if (!(length(dir) > 0.f)) p.fail("distant light: from and to coincide");
    if (p.has("illuminance")) {
      float e = p.get_float("illuminance", -1.f);
      if (e > 0.f && L.luminance() > 0.f) L = L * (e / L.luminance());
    }
    light = make_at(p, [&] { return make_directional_light(normalize(dir), L); });
  } else if (type == "infinite" && !p.has("filename")) {
    RGB L = emission(ctx, p, "L");
    if (p.has("illuminance")) {
      float e = p.get_float("illuminance", -1.f);  // upper hemisphere: E = pi L
      if (e > 0.f && L.luminance() > 0.f) L = L * (e / (kPi * L.luminance()));
    }
    p.ignore("portal");
    light = make_at(p, [&] { return make_constant_light(L); });
  } else {
    ctx.warnings().add("{}: {}: light type '{}'{} is not supported; ignored", p.loc().str(), p.context(), type,
                       type == "infinite" ? " with an image (pbrt-v4's equal-area octahedral map)" : "");
    p.ignore_all();
  }
  p.report_unused(ctx.warnings());
  if (light) ctx.scene.lights.push_back(std::move(light));
}

}  // namespace ml::pbrt
