#include "interop/npz.h"

#include <array>
#include <cstring>
#include <fstream>
#include <limits>

#include "core/error.h"

namespace bigrasp::interop {
namespace {

template <typename T>
std::string RawBytes(const std::vector<T>& v) {
  // Little-endian hosts only (x86-64, aarch64: what bigrasp builds on); the file says '<'.
  static_assert(sizeof(T) <= 8);
  std::string out(v.size() * sizeof(T), '\0');
  if (!v.empty()) std::memcpy(out.data(), v.data(), out.size());
  return out;
}

int64_t Items(const std::vector<int64_t>& shape) {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

template <typename T>
NpyArray Make(const std::string& name, const char* descr, const std::vector<T>& v, std::vector<int64_t> shape) {
  if (Items(shape) != static_cast<int64_t>(v.size()))
    throw InternalError(StrCat("npz member '", name, "': ", v.size(), " values for its shape"));
  return NpyArray{name, descr, std::move(shape), RawBytes(v)};
}

// Decodes UTF-8 into code points (invalid bytes become U+FFFD).
std::vector<uint32_t> CodePoints(const std::string& s) {
  std::vector<uint32_t> out;
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    int len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    if (len == 0 || i + len > s.size()) {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    uint32_t cp = len == 1 ? c : c & (0x7F >> len);
    for (int k = 1; k < len; ++k) cp = (cp << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3F);
    out.push_back(cp);
    i += len;
  }
  return out;
}

void Put16(std::string* o, uint32_t v) {
  o->push_back(static_cast<char>(v & 0xFF));
  o->push_back(static_cast<char>((v >> 8) & 0xFF));
}
void Put32(std::string* o, uint32_t v) {
  Put16(o, v & 0xFFFF);
  Put16(o, v >> 16);
}

}  // namespace

NpyArray NpyF64(const std::string& n, const std::vector<double>& v, std::vector<int64_t> s) { return Make(n, "<f8", v, std::move(s)); }
NpyArray NpyF32(const std::string& n, const std::vector<float>& v, std::vector<int64_t> s) { return Make(n, "<f4", v, std::move(s)); }
NpyArray NpyI64(const std::string& n, const std::vector<int64_t>& v, std::vector<int64_t> s) { return Make(n, "<i8", v, std::move(s)); }
NpyArray NpyI8(const std::string& n, const std::vector<int8_t>& v, std::vector<int64_t> s) { return Make(n, "|i1", v, std::move(s)); }
NpyArray NpyU8(const std::string& n, const std::vector<uint8_t>& v, std::vector<int64_t> s) { return Make(n, "|u1", v, std::move(s)); }

NpyArray NpyStrings(const std::string& name, const std::vector<std::string>& v) {
  std::vector<std::vector<uint32_t>> cps;
  size_t width = 1;
  for (const std::string& s : v) {
    cps.push_back(CodePoints(s));
    width = std::max(width, cps.back().size());
  }
  std::vector<uint32_t> flat(v.size() * width, 0);
  for (size_t i = 0; i < cps.size(); ++i) std::copy(cps[i].begin(), cps[i].end(), flat.begin() + i * width);
  NpyArray a{name, "<U" + std::to_string(width), {static_cast<int64_t>(v.size())}, RawBytes(flat)};
  return a;
}

std::string NpyFile(const NpyArray& a) {
  // Python's tuple syntax: "()", "(n,)", "(a, b, c)".
  std::string shape = "(";
  for (size_t i = 0; i < a.shape.size(); ++i) shape += (i ? ", " : "") + std::to_string(a.shape[i]);
  shape += a.shape.size() == 1 ? ",)" : ")";
  std::string header = "{'descr': '" + a.descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
  // magic (6) + version (2) + header length (2) + header + padding + '\n': a multiple of 64.
  const size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header.push_back('\n');
  std::string out("\x93NUMPY\x01\x00", 8);
  Put16(&out, static_cast<uint32_t>(header.size()));
  out += header;
  out += a.bytes;
  return out;
}

uint32_t Crc32(const std::string& data) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : data) c = table[(c ^ b) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void WriteNpz(const std::string& path, const std::vector<NpyArray>& arrays) {
  std::string zip, central;
  constexpr uint64_t kLimit = std::numeric_limits<uint32_t>::max();
  for (const NpyArray& a : arrays) {
    const std::string name = a.name + ".npy";
    const std::string data = NpyFile(a);
    if (data.size() >= kLimit || zip.size() >= kLimit)
      Fail("write npz '", path, "': member '", name, "' or the archive is 4 GiB or more (no ZIP64 support)");
    const uint32_t crc = Crc32(data), size = static_cast<uint32_t>(data.size());
    const uint32_t offset = static_cast<uint32_t>(zip.size());
    // Local file header: version 2.0, no flags, stored (0), time/date 0 (1980-01-01, deterministic).
    Put32(&zip, 0x04034b50);
    Put16(&zip, 20);
    Put16(&zip, 0);
    Put16(&zip, 0);
    Put32(&zip, 0);
    Put32(&zip, crc);
    Put32(&zip, size);
    Put32(&zip, size);
    Put16(&zip, static_cast<uint32_t>(name.size()));
    Put16(&zip, 0);
    zip += name;
    zip += data;
    // Central directory entry.
    Put32(&central, 0x02014b50);
    Put16(&central, 20);
    Put16(&central, 20);
    Put16(&central, 0);
    Put16(&central, 0);
    Put32(&central, 0);
    Put32(&central, crc);
    Put32(&central, size);
    Put32(&central, size);
    Put16(&central, static_cast<uint32_t>(name.size()));
    Put16(&central, 0);
    Put16(&central, 0);
    Put16(&central, 0);
    Put16(&central, 0);
    Put32(&central, 0);
    Put32(&central, offset);
    central += name;
  }
  if (zip.size() + central.size() >= kLimit) Fail("write npz '", path, "': the archive is 4 GiB or more (no ZIP64 support)");
  const uint32_t cd_offset = static_cast<uint32_t>(zip.size());
  zip += central;
  Put32(&zip, 0x06054b50);
  Put16(&zip, 0);
  Put16(&zip, 0);
  Put16(&zip, static_cast<uint32_t>(arrays.size()));
  Put16(&zip, static_cast<uint32_t>(arrays.size()));
  Put32(&zip, static_cast<uint32_t>(central.size()));
  Put32(&zip, cd_offset);
  Put16(&zip, 0);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) Fail("write npz '", path, "': cannot open for writing");
  f.write(zip.data(), static_cast<std::streamsize>(zip.size()));
  f.close();
  if (!f) Fail("write npz '", path, "': write failed (disk full?)");
}

}  // namespace bigrasp::interop
