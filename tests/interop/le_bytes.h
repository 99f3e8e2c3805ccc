// Little-endian integers read from a byte string (the tests of the npz and GLB writers).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace bigrasp::interop::testing {

inline uint32_t U32(const std::string& s, size_t at) {
  uint32_t v = 0;
  for (int k = 3; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(s[at + k]);
  return v;
}
inline uint32_t U16(const std::string& s, size_t at) {
  return static_cast<unsigned char>(s[at]) | (static_cast<unsigned char>(s[at + 1]) << 8);
}

}  // namespace bigrasp::interop::testing
