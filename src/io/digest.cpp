// The SHA-256 of an input in lowercase hex, computed with OpenSSL's EVP interface.
#include "leverarm/io/digest.hpp"

#include <fmt/format.h>
#include <openssl/evp.h>

#include <array>

#include "leverarm/core/error.hpp"

namespace leverarm::io {

std::string sha256_hex(std::string_view bytes) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest.data(), &length, EVP_sha256(), nullptr) != 1)
    throw InternalError("SHA-256: OpenSSL's EVP_Digest failed");
  std::string hex;
  hex.reserve(std::size_t{2} * length);
  for (unsigned int i = 0; i < length; ++i) hex += fmt::format("{:02x}", digest[i]);
  return hex;
}

}  // namespace leverarm::io
