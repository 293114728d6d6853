// Textures: a colour (or scalar) as a function of surface uv. Bitmaps are stored linear;
// colour bitmaps are decoded from sRGB at load (Mitsuba's default for 8-bit files).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/color.h"
#include "core/transform.h"
#include "core/vec.h"

namespace ml {

class Texture {
 public:
  virtual ~Texture() = default;
  virtual RGB eval(Vec2 uv) const = 0;
  // Mean over the texture's domain: the albedo a sampler or a light-tree bound can rely on.
  virtual RGB mean() const = 0;
  // Largest value anywhere: what a conservative bound (Lightcuts, §6.2) must use.
  virtual RGB max_value() const = 0;
  virtual bool is_constant() const { return false; }
  virtual std::string to_string() const = 0;
};

class ConstantTexture final : public Texture {
 public:
  explicit ConstantTexture(RGB v) : v_(v) {}
  RGB eval(Vec2) const override { return v_; }
  RGB mean() const override { return v_; }
  RGB max_value() const override { return v_; }
  bool is_constant() const override { return true; }
  std::string to_string() const override;
  RGB value() const { return v_; }

 private:
  RGB v_;
};

// uv is transformed by to_uv (Mitsuba's `to_uv`), then wrapped (repeat).
class BitmapTexture final : public Texture {
 public:
  enum class Filter { Nearest, Bilinear };
  BitmapTexture(std::string name, int width, int height, std::vector<RGB> texels, Filter filter, const Transform& to_uv);
  RGB eval(Vec2 uv) const override;
  RGB mean() const override { return mean_; }
  RGB max_value() const override { return max_; }
  std::string to_string() const override;
  int width() const { return w_; }
  int height() const { return h_; }
  // The constructor's arguments (scene writers).
  const std::string& name() const { return name_; }
  const std::vector<RGB>& texels() const { return texels_; }
  Filter filter() const { return filter_; }
  const Transform& to_uv() const { return to_uv_; }

 private:
  std::string name_;
  int w_, h_;
  std::vector<RGB> texels_;  // row 0 is the top of the image; v = 0 is the bottom (OBJ/Mitsuba)
  Filter filter_;
  Transform to_uv_;
  RGB mean_, max_;
};

// Mitsuba 3's checkerboard (after to_uv): color0 where (frac(u) > 0.5) == (frac(v) > 0.5), else
// color1; four checks per unit square of uv, color0 in the lower-left and upper-right quarters.
class CheckerboardTexture final : public Texture {
 public:
  CheckerboardTexture(RGB c0, RGB c1, const Transform& to_uv) : c0_(c0), c1_(c1), to_uv_(to_uv) {}
  RGB eval(Vec2 uv) const override;
  RGB mean() const override { return (c0_ + c1_) * 0.5f; }
  RGB max_value() const override { return RGB(std::max(c0_.r, c1_.r), std::max(c0_.g, c1_.g), std::max(c0_.b, c1_.b)); }
  std::string to_string() const override;
  // The constructor's arguments (scene writers).
  RGB color0() const { return c0_; }
  RGB color1() const { return c1_; }
  const Transform& to_uv() const { return to_uv_; }

 private:
  RGB c0_, c1_;
  Transform to_uv_;
};

using TextureRef = std::shared_ptr<const Texture>;
inline TextureRef constant_texture(RGB v) { return std::make_shared<ConstantTexture>(v); }
// t itself when it is constant, else a constant of its value at uv (BSDF::with_textures_at).
inline TextureRef texture_at(const TextureRef& t, Vec2 uv) { return t->is_constant() ? t : constant_texture(t->eval(uv)); }

}  // namespace ml
