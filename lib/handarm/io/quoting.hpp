// Values quoted for their two readers: a person reading a message (an error that quotes what the user gave)
// and a POSIX shell (a command line handarm prints for pasting).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace handarm::io {

// The most of a value a message quotes: a name or a number fits whole; a 900,000-character frame name would
// make a 900,000-character message.
constexpr std::size_t kQuotedPrefixCharacters = 80;
// The most of a path (or a URL) a message quotes: the longest a path may be (PATH_MAX), so that a real one is
// never cut, where its end says the most.
constexpr std::size_t kQuotedPathCharacters = 4096;

// `value` in single quotes, for a message; a value of more than `max_characters` characters (UTF-8 characters,
// never half of one) as its first ones and its length: 'nnnn...' (900000 characters).
std::string quoted(std::string_view value, std::size_t max_characters = kQuotedPrefixCharacters);

// `value` as one word of a POSIX shell: in single quotes, each ' as '\'' (nothing inside is expanded).
std::string shellQuoted(std::string_view value);

}  // namespace handarm::io
