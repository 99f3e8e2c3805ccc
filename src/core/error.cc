#include "core/error.h"

namespace bigrasp::detail {

void ThrowInternal(const char* file, int line, const char* cond, const std::string& msg) {
  throw InternalError(StrCat("internal error at ", file, ":", line, ": check '", cond, "' failed",
                             msg.empty() ? "" : ": ", msg));
}

}  // namespace bigrasp::detail
