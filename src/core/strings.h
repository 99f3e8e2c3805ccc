// String helpers used across the layers, one copy each: printf-style formatting, stream
// concatenation, lengths in millimetres, file stems.
#pragma once

#include <sstream>
#include <string>

namespace bigrasp {

/// The args as an ostream prints them, concatenated; floating-point numbers with `Precision`
/// significant digits (17: every double exactly, for error messages; 3-4: for report lines).
template <int Precision = 17, typename... Args>
std::string StrCat(const Args&... args) {
  std::ostringstream os;
  os.precision(Precision);
  (os << ... << args);
  return os.str();
}

/// A length given in metres as millimetres with one decimal: "12.3 mm".
std::string Mm(double metres);

/// The file name without folder and last extension: "/a/b/mug.obj" -> "mug" (".obj" -> ".obj").
std::string FileStem(const std::string& path);

/// snprintf into a string of the needed length; the compiler checks the format against the args.
std::string StrPrintf(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace bigrasp
