// Text from users and files made safe to print as one line of valid UTF-8:
// an error message that quotes a name holding a newline stays one line, and
// a name that is not UTF-8 cannot break a JSON or SVG document.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace innik {

// `text` with each control character (U+0000..U+001F, U+007F) written as
// \n, \r, \t or \xNN, a backslash as itself, and each byte that is not part
// of valid UTF-8 (a stray continuation byte, a truncated, overlong or
// surrogate sequence) as \xNN. Valid UTF-8 passes unchanged.
std::string one_line(std::string_view text);

// The longest prefix of valid-UTF-8 `text` of at most `max_bytes` that does
// not end inside a character.
std::string_view cut_at_character(std::string_view text, std::size_t max_bytes);

// The length of the valid UTF-8 sequence starting at text[at], or 0 when the
// byte there does not start one.
std::size_t utf8_sequence_length(std::string_view text, std::size_t at);

}  // namespace innik
