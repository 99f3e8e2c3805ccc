// Shared by the libFuzzer harnesses (tests/fuzz/fuzz_*.cc): a scratch folder per process and file
// writing. The harnesses hand the fuzzer's bytes to the project's real loaders through files, as
// the CLI reads them.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace bigrasp::fuzz {

/// /tmp/bigrasp_fuzz_<harness>_<pid>/, created on first use and removed at exit.
inline const std::string& ScratchDir(const char* harness) {
  static const std::string dir = [&] {
    const std::string d = std::string("/tmp/bigrasp_fuzz_") + harness + "_" + std::to_string(::getpid());
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    static std::string to_remove = d;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(to_remove, ec);
    });
    return d;
  }();
  return dir;
}

/// Called with the message of a clean rejection (bigrasp::Error). Silent unless the environment sets
/// BIGRASP_FUZZ_VERBOSE=1 (then it prints the line the CLI would print): to see why a seed or a
/// reproducer is rejected, run `BIGRASP_FUZZ_VERBOSE=1 build-fuzz/fuzz/fuzz_X FILE`.
inline void Rejected(const char* message) {
  static const bool verbose = [] {
    const char* v = std::getenv("BIGRASP_FUZZ_VERBOSE");
    return v != nullptr && v[0] == '1';
  }();
  if (verbose) std::fprintf(stderr, "rejected: %s\n", message);
}

/// Writes bytes to path (truncating); aborts if that fails (a harness problem, not a finding).
inline void WriteFileOrDie(const std::string& path, const uint8_t* data, size_t size) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr || (size > 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
    std::fprintf(stderr, "fuzz harness: cannot write '%s'\n", path.c_str());
    std::abort();
  }
}

inline void WriteFileOrDie(const std::string& path, const std::string& bytes) {
  WriteFileOrDie(path, reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
}

}  // namespace bigrasp::fuzz
