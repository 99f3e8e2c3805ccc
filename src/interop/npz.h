// numpy's .npy / .npz files written from C++ (no Python needed to make them): an .npz is a zip
// archive of .npy members, stored uncompressed, as numpy.savez writes it; `numpy.load(path)` reads
// it without allow_pickle (every member is a plain array: numbers or fixed-width unicode).
// Format: NEP 1 (.npy version 1.0: magic, header dict {'descr', 'fortran_order', 'shape'} padded
// to 64 bytes), the zip APPNOTE's local headers + central directory (no ZIP64: an archive and each
// member stay under 4 GiB; larger ones are refused with an Error).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace bigrasp::interop {

/// One array member of an .npz: row-major data of `shape` with numpy dtype `descr` ('<f8', '<f4',
/// '<i8', '<i4', '|i1', '|u1', '<U<n>').
struct NpyArray {
  std::string name;  ///< member name without ".npy"
  std::string descr;
  std::vector<int64_t> shape;
  std::string bytes;  ///< the raw little-endian data, product(shape) items
};

NpyArray NpyF64(const std::string& name, const std::vector<double>& v, std::vector<int64_t> shape);
NpyArray NpyF32(const std::string& name, const std::vector<float>& v, std::vector<int64_t> shape);
NpyArray NpyI64(const std::string& name, const std::vector<int64_t>& v, std::vector<int64_t> shape);
NpyArray NpyI8(const std::string& name, const std::vector<int8_t>& v, std::vector<int64_t> shape);
NpyArray NpyU8(const std::string& name, const std::vector<uint8_t>& v, std::vector<int64_t> shape);
/// A 1-D array of strings as numpy's fixed-width unicode ('<U<longest>', UTF-32LE; ASCII and UTF-8
/// input decoded).
NpyArray NpyStrings(const std::string& name, const std::vector<std::string>& v);

/// The bytes of one .npy file.
std::string NpyFile(const NpyArray& a);
/// CRC-32 (IEEE 802.3, the zip checksum) of `data`.
uint32_t Crc32(const std::string& data);
/// Writes `arrays` as an .npz (members "<name>.npy" in the given order). Throws Error "write npz
/// '<path>': ..." when the file cannot be written or is too large for a plain zip.
void WriteNpz(const std::string& path, const std::vector<NpyArray>& arrays);

}  // namespace bigrasp::interop
