// libFuzzer harness: the image readers. The file extension is chosen from the content (EXR,
// PFM, PNG, JPEG, Radiance HDR signatures; TGA, which has none, for everything else), so seeds
// from the scenes keep their bytes and the mutations that keep a signature reach its reader.
#include <cstring>

#include "core/image.h"
#include "fuzz_loader.h"

namespace {

const char* extension_for(const uint8_t* d, size_t n) {
  auto starts = [&](const char* s, size_t len) { return n >= len && std::memcmp(d, s, len) == 0; };
  if (starts("\x76\x2f\x31\x01", 4)) return ".exr";
  if (starts("PF", 2) || starts("Pf", 2)) return ".pfm";
  if (starts("\x89PNG", 4)) return ".png";
  if (starts("\xff\xd8", 2)) return ".jpg";
  if (starts("#?", 2)) return ".hdr";
  return ".tga";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return ml::fuzz::run_on_file(data, size, extension_for(data, size), [](const std::string& p) { ml::read_image(p); });
}
