#include "handarm/io/quoting.hpp"

namespace handarm::io {
namespace {

// The bytes that continue a UTF-8 character (10xxxxxx) start none.
bool continuesACharacter(char byte) { return (static_cast<unsigned char>(byte) & 0xC0) == 0x80; }

}  // namespace

std::string quoted(std::string_view value, std::size_t max_characters) {
  std::size_t characters = 0;
  std::size_t prefix_bytes = value.size();
  for (std::size_t i = 0; i < value.size(); ++i) {
    if (continuesACharacter(value[i])) continue;
    if (characters == max_characters) prefix_bytes = i;
    ++characters;
  }
  if (characters <= max_characters) return "'" + std::string(value) + "'";
  return "'" + std::string(value.substr(0, prefix_bytes)) + "...' (" + std::to_string(characters) + " characters)";
}

std::string shellQuoted(std::string_view value) {
  std::string word = "'";
  for (const char c : value) word += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return word + "'";
}

}  // namespace handarm::io
