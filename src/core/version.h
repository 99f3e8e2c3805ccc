#pragma once

#include <string>

namespace bigrasp {

/// "0.1.0"
std::string Version();
/// Short git SHA of the source tree at configure time, or "unknown".
std::string GitSha();
/// Host name and CPU model, for provenance records.
std::string HostName();
std::string CpuModel();
/// UTC time as ISO-8601 "YYYY-MM-DDTHH:MM:SSZ".
std::string UtcNowIso8601();

}  // namespace bigrasp
