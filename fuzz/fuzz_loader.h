// Shared by the libFuzzer harnesses: the input goes to a temporary file with the loader's
// extension (the loaders read files, as users' scenes are files), and every ml::Error is an
// expected outcome; anything else (a crash, a sanitizer report, another exception) is a finding.
#pragma once
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>

#include "core/error.h"

namespace ml::fuzz {

template <class F>
int run_on_file(const uint8_t* data, size_t size, const char* ext, F&& load) {
  static const std::string prefix = std::string("/tmp/manylight-fuzz-") + std::to_string(::getpid());
  const std::string path = prefix + ext;
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  } else {
    return 0;
  }
  try {
    load(path);
  } catch (const Error&) {
    // a clear error: what bad input must give
  }
  return 0;
}

}  // namespace ml::fuzz
