#include "app/merge_command.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <numeric>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image.h"
#include "io/part_exr.h"

namespace ml {

namespace {

// Pixels that lack passes [first, last) (the first gap), gathered by that gap for the report.
struct Gap {
  PixelBounds box{1 << 30, -1, 1 << 30, -1};
  size_t pixels = 0;
  void add(int x, int y) {
    box = PixelBounds{std::min(box.x0, x), std::max(box.x1, x + 1), std::min(box.y0, y), std::max(box.y1, y + 1)};
    ++pixels;
  }
};

}  // namespace

int run_merge(const std::vector<std::string>& paths, const std::vector<std::string>& outputs, float exposure) {
  if (paths.empty()) fail("merge: give the part files");
  if (outputs.empty()) fail("merge: give the output image(s) with -o");
  for (const auto& o : outputs) check_image_output(o);
  std::vector<RenderPart> parts;
  for (const auto& p : paths) {
    parts.push_back(read_part(p));
    const RenderPart& a = parts.front();
    const RenderPart& b = parts.back();
    if (b.fingerprint != a.fingerprint || b.method != a.method || b.width != a.width || b.height != a.height ||
        b.total_passes != a.total_passes || b.total_spp != a.total_spp)
      fail("merge: '{}' is a part of another job than '{}' (scene, method or options differ: fingerprint {:016x}, {} "
           "{}x{}, {} passes, against {:016x}, {} {}x{}, {} passes)",
           p, paths.front(), b.fingerprint, b.method, b.width, b.height, b.total_passes, a.fingerprint, a.method,
           a.width, a.height, a.total_passes);
  }
  const int w = parts[0].width, h = parts[0].height, total = parts[0].total_passes;
  // Each pixel's passes must be covered once, from 0 on, with no gap: walk the parts in pass
  // order and keep, per pixel, how far its passes reach.
  std::vector<size_t> order(parts.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](size_t i, size_t j) { return parts[i].pass_begin < parts[j].pass_begin; });
  std::vector<int> reach(size_t(w) * size_t(h), 0);
  std::vector<int> owner(reach.size(), -1);  // the part that took the pixel to `reach`
  std::map<std::pair<int, int>, Gap> gaps;   // (first missing pass, next covered pass) -> pixels
  std::vector<uint8_t> broken(reach.size(), 0);
  for (size_t k : order) {
    const RenderPart& p = parts[k];
    for (int y = p.bounds.y0; y < p.bounds.y1; ++y)
      for (int x = p.bounds.x0; x < p.bounds.x1; ++x) {
        const size_t i = size_t(y) * size_t(w) + size_t(x);
        if (p.pass_begin < reach[i])
          fail("merge: '{}' (passes {}:{}) and '{}' both hold passes of pixel ({}, {}): parts must not overlap",
               paths[k], p.pass_begin, p.pass_end, paths[size_t(owner[i])], x, y);
        if (p.pass_begin > reach[i] && !broken[i]) {
          gaps[{reach[i], p.pass_begin}].add(x, y);
          broken[i] = 1;
        }
        reach[i] = p.pass_end;
        owner[i] = int(k);
      }
  }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * size_t(w) + size_t(x);
      if (!broken[i] && reach[i] < total) gaps[{reach[i], total}].add(x, y);
    }
  if (!gaps.empty()) {
    size_t incomplete = 0;
    std::string what;
    int listed = 0;
    for (const auto& [range, g] : gaps) {
      incomplete += g.pixels;
      if (++listed <= 6)
        what += fmt::format("\n  passes {}:{} missing for {} pixels within [{},{}) x [{},{})", range.first, range.second,
                            g.pixels, g.box.x0, g.box.x1, g.box.y0, g.box.y1);
    }
    if (listed > 6) what += fmt::format("\n  ... and {} more gaps", listed - 6);
    fail("merge: the parts do not cover the job ({}x{} pixels, passes 0:{}): {} of {} pixels lack passes (a part is "
         "missing or its process died); nothing written:{}",
         w, h, total, incomplete, size_t(w) * size_t(h), what);
  }
  // Add in pass order (order is sorted by first pass): the whole job's sums, bit for bit.
  std::vector<Film::Pixel> sums(size_t(w) * size_t(h));
  Film film(w, h);
  for (size_t k : order)
    if (parts[k].pass_begin == 0) {
      const RenderPart& p = parts[k];
      size_t j = 0;
      for (int y = p.bounds.y0; y < p.bounds.y1; ++y)
        for (int x = p.bounds.x0; x < p.bounds.x1; ++x) sums[size_t(y) * size_t(w) + size_t(x)] = p.sums[j++];
    }
  film.restore(std::move(sums));
  for (size_t k : order)
    for (const PassDelta& d : parts[k].layers) d.add_to(film);
  const Image image = film.image();
  std::vector<std::unique_ptr<AtomicFile>> files;
  for (const auto& o : outputs) {
    files.push_back(std::make_unique<AtomicFile>(o));
    write_image_to(*files.back(), image, exposure);
  }
  for (auto& f : files) f->commit();
  std::string names;
  for (const auto& o : outputs) names += (names.empty() ? "" : ", ") + o;
  std::printf("merge: %zu parts, %dx%d, passes 0:%d (%d spp), %s -> %s\n", parts.size(), w, h, total,
              parts[0].total_spp, parts[0].method.c_str(), names.c_str());
  return 0;
}

}  // namespace ml
