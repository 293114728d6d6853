#include "core/memory.h"

#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdlib>

#include <fmt/format.h>

#include "core/error.h"

namespace ml {

uint64_t physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? uint64_t(pages) * uint64_t(size) : 0;
}

uint64_t parse_byte_size(const std::string& text, const std::string& what) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  std::string unit(end ? end : "");
  for (char& c : unit) c = char(std::toupper(static_cast<unsigned char>(c)));
  double scale = 0;
  if (unit.empty() || unit == "B") scale = 1;
  else if (unit == "K" || unit == "KB") scale = 1024.0;
  else if (unit == "M" || unit == "MB") scale = 1024.0 * 1024.0;
  else if (unit == "G" || unit == "GB") scale = 1024.0 * 1024.0 * 1024.0;
  else if (unit == "T" || unit == "TB") scale = 1024.0 * 1024.0 * 1024.0 * 1024.0;
  if (end == text.c_str() || scale == 0 || !std::isfinite(v) || !(v > 0) || v * scale > 1.8e19)
    fail("{} '{}' is not a size (a positive number with an optional K, M, G or T)", what, text);
  return uint64_t(v * scale);
}

std::string format_bytes(double b) {
  if (b >= 1024.0 * 1024.0 * 1024.0) return fmt::format("{:.1f} GB", b / (1024.0 * 1024.0 * 1024.0));
  if (b >= 1024.0 * 1024.0) return fmt::format("{:.0f} MB", b / (1024.0 * 1024.0));
  return fmt::format("{:.0f} KB", b / 1024.0);
}

}  // namespace ml
