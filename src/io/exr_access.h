// What other EXR readers and writers of manylight (the farm parts, render/part_file.h) share
// with the image reader: the header checks that run before OpenEXR opens a file, and the
// output stream over an atomic file.
#pragma once
#include <memory>
#include <string>

#include <OpenEXR/ImfIO.h>

#include "core/atomic_file.h"

namespace ml {

// OpenEXR's size limits and the attribute-size walk (image_io.cpp); throws ml::Error naming
// the file when its header is damaged.
void check_exr_before_open(const std::string& path);
std::unique_ptr<Imf::OStream> exr_output_stream(AtomicFile& file);

}  // namespace ml
