#pragma once

#include <string>

namespace bigrasp {

/// Lower-case hex SHA-256 of a byte string.
std::string Sha256Hex(const std::string& bytes);
/// SHA-256 of a file's content; throws Error naming the file if unreadable.
std::string Sha256File(const std::string& path);
/// The whole content of a file; throws Error "read 'path': <reason>".
std::string ReadFile(const std::string& path);

}  // namespace bigrasp
