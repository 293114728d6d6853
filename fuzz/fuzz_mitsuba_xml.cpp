// libFuzzer harness: the Mitsuba XML reader and scene builder.
#include "fuzz_loader.h"
#include "io/loaders.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return ml::fuzz::run_on_file(data, size, ".xml", [](const std::string& p) { ml::load_mitsuba_xml(p); });
}
