// Memory figures for refusing a render that cannot fit (--memory-limit).
#pragma once
#include <cstdint>
#include <string>

namespace ml {

// The machine's physical memory in bytes (0 when unknown).
uint64_t physical_memory_bytes();
// "512M", "8G", "1.5GB", "1000000" (bytes); throws ml::Error naming `what` otherwise.
uint64_t parse_byte_size(const std::string& text, const std::string& what);
// "3.2 GB", "512 MB", "12 KB".
std::string format_bytes(double bytes);

}  // namespace ml
