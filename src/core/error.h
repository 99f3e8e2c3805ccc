// Error policy (see docs/errors.md):
//  - BIGRASP_DASSERT: debug-only developer invariants.
//  - BIGRASP_CHECK: always-on invariant; throws InternalError (a bug, not bad input).
//  - bigrasp::Error: bad user input (file, argument, database). Message names the operation, the
//    rule and the bad value, e.g. "load mesh 'vase.obj': 0 triangles; expected a closed mesh".
//    Caught only in main() and tests.
#pragma once

#include <cassert>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/strings.h"

namespace bigrasp {

/// Bad input from the user: one line, names the file/argument and the problem.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// A broken internal invariant (a bug).
class InternalError : public std::logic_error {
 public:
  explicit InternalError(const std::string& what) : std::logic_error(what) {}
};

namespace detail {
[[noreturn]] void ThrowInternal(const char* file, int line, const char* cond, const std::string& msg);
}  // namespace detail

/// Throws bigrasp::Error with the concatenation of args.
template <typename... Args>
[[noreturn]] void Fail(const Args&... args) {
  throw Error(StrCat(args...));
}

}  // namespace bigrasp

#define BIGRASP_CHECK(cond, ...)                                                           \
  do {                                                                                      \
    if (!(cond)) ::bigrasp::detail::ThrowInternal(__FILE__, __LINE__, #cond,                \
                                                  ::bigrasp::StrCat("", __VA_ARGS__)); \
  } while (0)

#define BIGRASP_DASSERT(cond) assert(cond)
