// JSON text helpers shared by the file loaders (private to the library):
// message quoting, shapes in messages, and the depth-limited syntax check
// that runs before any JSON document is built from untrusted bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace innik::detail {

// JSON-quotes text for messages, replacing invalid UTF-8 rather than
// throwing (names in untrusted files are unchecked).
std::string quote(const std::string& text);

// "[2, 3]"; a dimension of -1 (any size) prints as "any".
std::string shape_text(const std::vector<std::int64_t>& shape);

// Empty when text is syntactically valid JSON nested at most max_depth
// levels deep; otherwise what is wrong ("syntax error at byte 12", "nested
// more than 64 levels deep"). Runs as a SAX pass, so a pathological
// "[[[[..." costs no memory beyond the text.
std::string json_problem(std::string_view text, std::size_t max_depth);

}  // namespace innik::detail
