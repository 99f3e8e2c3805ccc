#pragma once

#include <string>

namespace bigrasp {

/// "0.1.0"
std::string Version();
/// 12-hex git SHA of HEAD when this binary was built, with "-dirty" appended when tracked files differed
/// from HEAD; "unknown" outside a git checkout. Regenerated on every build (cmake/git_sha.cmake).
std::string GitSha();
/// Host name and CPU model, for provenance records.
std::string HostName();
std::string CpuModel();
/// UTC time as ISO-8601 "YYYY-MM-DDTHH:MM:SSZ".
std::string UtcNowIso8601();

}  // namespace bigrasp
