#pragma once
/// @file
/// The SHA-256 of an input, in lowercase hex, so that a report says exactly which file it came
/// from (OpenSSL's libcrypto).
#include <string>
#include <string_view>

namespace leverarm::io {

[[nodiscard]] std::string sha256_hex(std::string_view bytes);

}  // namespace leverarm::io
