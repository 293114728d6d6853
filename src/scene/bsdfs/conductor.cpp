// Mitsuba's `conductor`; see conductor.h.
#include "scene/bsdfs/conductor.h"

#include <fmt/format.h>

#include "core/error.h"
#include "scene/bsdf_visitor.h"
#include "scene/bsdfs.h"
#include "scene/bsdfs/fresnel.h"

namespace ml {

BSDFSample Conductor::sample(const BSDFContext& ctx, const Vec3& wo, float, Vec2) const {
  BSDFSample s;
  if (wo.z <= 0.f) return s;
  s.wi = reflect_local(wo);
  s.pdf = 1.f;
  s.weight = spec_->eval(ctx.uv) * fresnel_conductor(wo.z, eta_, k_);
  s.lobe = kLobeSpecular | kLobeReflection;
  return s;
}

RGB Conductor::albedo(const BSDFContext& ctx) const { return spec_->eval(ctx.uv) * fresnel_conductor(1.f, eta_, k_); }

std::string Conductor::to_string() const {
  return fmt::format("Conductor[eta=({}, {}, {}), k=({}, {}, {}), specular_reflectance={}]", eta_.r, eta_.g, eta_.b,
                     k_.r, k_.g, k_.b, spec_->to_string());
}

void Conductor::accept(BSDFVisitor& visitor) const { visitor.visit(*this); }

BSDFRef make_conductor(RGB eta, RGB k, TextureRef specular_reflectance) {
  if (!specular_reflectance) fail("conductor: the 'specular_reflectance' texture is missing");
  if (!eta.is_finite() || !k.is_finite() || eta.has_negative() || k.has_negative())
    fail("conductor: eta and k must be finite and non-negative, got eta=({}, {}, {}), k=({}, {}, {})", eta.r, eta.g,
         eta.b, k.r, k.g, k.b);
  return std::make_shared<Conductor>(eta, k, std::move(specular_reflectance));
}

}  // namespace ml
