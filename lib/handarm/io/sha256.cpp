#include "handarm/io/sha256.hpp"

#include <sodium.h>

#include <stdexcept>

namespace handarm::io {

std::string sha256Hex(std::string_view bytes) {
  if (sodium_init() < 0) throw std::runtime_error("libsodium cannot start (sodium_init failed)");
  unsigned char digest[crypto_hash_sha256_BYTES];
  crypto_hash_sha256(digest, reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size());
  char hex[2 * crypto_hash_sha256_BYTES + 1];
  sodium_bin2hex(hex, sizeof hex, digest, sizeof digest);
  return hex;
}

}  // namespace handarm::io
