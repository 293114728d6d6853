// libFuzzer harness: the PLY mesh reader (ASCII and binary).
#include "fuzz_loader.h"
#include "io/loaders.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return ml::fuzz::run_on_file(data, size, ".ply", [](const std::string& p) {
    ml::Warnings w;
    ml::read_ply_mesh(p, w).validate();
  });
}
