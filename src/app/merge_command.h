// `manylight merge part*.exr -o final.exr`: joins farm parts (io/part_exr.h) into the image
// the whole job renders, bit for bit. Refuses parts of other scenes or options (their
// fingerprints differ), parts that overlap, and a set that leaves any pixel without all of its
// passes: it names what is missing and writes nothing.
#pragma once
#include <string>
#include <vector>

namespace ml {

int run_merge(const std::vector<std::string>& parts, const std::vector<std::string>& outputs, float exposure);

}  // namespace ml
