#pragma once
/// @file
/// Output files are written whole or not at all: to a temporary file beside the target, then
/// renamed over it, so that a failure never leaves half a file behind.

#include <filesystem>
#include <string>

namespace leverarm::io {

/// @throws Error if the file cannot be written (the message names it).
void write_file_atomically(std::filesystem::path const& path, std::string const& content);

}  // namespace leverarm::io
