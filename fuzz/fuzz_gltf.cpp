// libFuzzer harness: the glTF 2.0 loader (tinygltf's JSON and GLB parsing, our accessor
// checks and scene building). Inputs starting with "glTF" are read as binary glTF.
#include "fuzz_loader.h"
#include "io/loaders.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool glb = size >= 4 && data[0] == 'g' && data[1] == 'l' && data[2] == 'T' && data[3] == 'F';
  return ml::fuzz::run_on_file(data, size, glb ? ".glb" : ".gltf", [](const std::string& p) { ml::load_gltf(p); });
}
