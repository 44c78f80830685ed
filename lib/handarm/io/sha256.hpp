// SHA-256 (FIPS 180-4, libsodium's) of a byte string, as 64 lowercase hex digits: the hash that names a run's
// config in run.json and in the run-description message.
#pragma once

#include <string>
#include <string_view>

namespace handarm::io {

std::string sha256Hex(std::string_view bytes);

}  // namespace handarm::io
