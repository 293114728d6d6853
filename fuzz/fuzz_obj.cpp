// libFuzzer harness: the OBJ mesh reader.
#include "fuzz_loader.h"
#include "io/loaders.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return ml::fuzz::run_on_file(data, size, ".obj", [](const std::string& p) {
    ml::Warnings w;
    ml::read_obj_mesh(p, w).validate();
  });
}
