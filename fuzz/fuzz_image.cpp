// libFuzzer harness: the image readers, by the first input byte: EXR, PFM or PNG.
#include "core/image.h"
#include "fuzz_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const char* const kExt[] = {".exr", ".pfm", ".png"};
  return ml::fuzz::run_on_file(data + 1, size - 1, kExt[data[0] % 3], [](const std::string& p) { ml::read_image(p); });
}
