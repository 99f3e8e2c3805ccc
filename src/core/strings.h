// printf-style formatting into a std::string (for log lines with fixed-precision numbers).
#pragma once

#include <string>

namespace bigrasp {

/// snprintf into a string of the needed length; the compiler checks the format against the args.
std::string StrPrintf(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace bigrasp
