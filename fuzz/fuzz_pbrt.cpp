// libFuzzer harness: the pbrt-v4 tokenizer, parser and scene builder.
#include "fuzz_loader.h"
#include "io/loaders.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return ml::fuzz::run_on_file(data, size, ".pbrt", [](const std::string& p) { ml::load_pbrt(p); });
}
