#include "render/pass_delta.h"

#include <bit>
#include <cstring>

#include "core/error.h"

namespace ml {

static_assert(std::endian::native == std::endian::little, "deltas are sent in the machine's order");

void PassDelta::add_to(Film& film) const {
  size_t i = 0;
  for (int y = bounds.y0; y < bounds.y1; ++y)
    for (int x = bounds.x0; x < bounds.x1; ++x, ++i)
      film.add_sum(x, y, RGB(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]), n[i]);
}

std::string PassDelta::serialize() const {
  std::string out;
  const int32_t head[5] = {pass, bounds.x0, bounds.x1, bounds.y0, bounds.y1};
  out.append(reinterpret_cast<const char*>(head), sizeof head);
  out.append(reinterpret_cast<const char*>(rgb.data()), rgb.size() * sizeof(float));
  out.append(reinterpret_cast<const char*>(n.data()), n.size() * sizeof(uint32_t));
  return out;
}

PassDelta PassDelta::deserialize(const std::string& bytes) {
  int32_t head[5];
  if (bytes.size() < sizeof head) fail("pass delta message of {} bytes is too short", bytes.size());
  std::memcpy(head, bytes.data(), sizeof head);
  PassDelta d;
  d.pass = head[0];
  d.bounds = PixelBounds{head[1], head[2], head[3], head[4]};
  const size_t px = d.bounds.area();
  if (d.bounds.empty() || bytes.size() != sizeof head + px * 16)
    fail("pass delta message of {} bytes does not hold pixels [{},{}) x [{},{})", bytes.size(), head[1], head[2],
         head[3], head[4]);
  d.rgb.resize(3 * px);
  d.n.resize(px);
  std::memcpy(d.rgb.data(), bytes.data() + sizeof head, 12 * px);
  std::memcpy(d.n.data(), bytes.data() + sizeof head + 12 * px, 4 * px);
  return d;
}

PassDelta render_pass_delta(const Scene& scene, Integrator& integrator, const RenderOptions& opt, const PassSlot& slot,
                            const PixelBounds& bounds, RenderStats& stats, const ProgressFn& progress) {
  Film film(scene.film.width, scene.film.height);
  RenderOptions o = opt;
  o.pixel_bounds = bounds;
  integrator.render_pass(scene, o, slot.pass, slot.first_sample, slot.spp, film, stats, progress);
  PassDelta d;
  d.pass = slot.pass;
  d.bounds = bounds;
  d.rgb.reserve(3 * bounds.area());
  d.n.reserve(bounds.area());
  const std::vector<Film::Pixel>& px = film.pixels();
  for (int y = bounds.y0; y < bounds.y1; ++y)
    for (int x = bounds.x0; x < bounds.x1; ++x) {
      const Film::Pixel& p = px[size_t(y) * size_t(film.width()) + size_t(x)];
      // One add_sum per pixel and pass (0 + float is exact): anything else cannot be replayed.
      if (double(float(p.r)) != p.r || double(float(p.g)) != p.g || double(float(p.b)) != p.b)
        fail("{}: pass {} added pixel ({}, {}) more than once; its passes cannot be split exactly",
             integrator.name(), slot.pass, x, y);
      d.rgb.insert(d.rgb.end(), {float(p.r), float(p.g), float(p.b)});
      d.n.push_back(p.n);
    }
  return d;
}

void append_rows(PassDelta& into, const PassDelta& band) {
  if (into.rgb.empty()) {
    into = band;
    return;
  }
  if (band.pass != into.pass || band.bounds.x0 != into.bounds.x0 || band.bounds.x1 != into.bounds.x1 ||
      band.bounds.y0 != into.bounds.y1)
    fail("pass {}: band [{},{}) does not follow rows [{},{})", band.pass, band.bounds.y0, band.bounds.y1,
         into.bounds.y0, into.bounds.y1);
  into.rgb.insert(into.rgb.end(), band.rgb.begin(), band.rgb.end());
  into.n.insert(into.n.end(), band.n.begin(), band.n.end());
  into.bounds.y1 = band.bounds.y1;
}

}  // namespace ml
