#include "core/xml_depth.hpp"

namespace innik::detail {
namespace {

// The position just past `end` at or after `from`, or npos.
std::size_t past(std::string_view xml, std::size_t from, std::string_view end) {
  const std::size_t at = xml.find(end, from);
  return at == std::string_view::npos ? at : at + end.size();
}

// The position just past the '>' that closes the tag opened at `from`,
// skipping quoted attribute values; npos when the tag never closes.
// *self_closing: the tag ends in "/>".
std::size_t past_tag(std::string_view xml, std::size_t from, bool* self_closing) {
  char quote = 0;
  for (std::size_t i = from; i < xml.size(); ++i) {
    const char c = xml[i];
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '>') {
      *self_closing = i > from && xml[i - 1] == '/';
      return i + 1;
    }
  }
  return std::string_view::npos;
}

bool starts(std::string_view xml, std::size_t at, std::string_view prefix) {
  return xml.substr(at, prefix.size()) == prefix;
}

}  // namespace

std::size_t xml_depth(std::string_view xml, std::size_t stop) {
  std::size_t depth = 0, deepest = 0, i = 0;
  while (i < xml.size()) {
    i = xml.find('<', i);
    if (i == std::string_view::npos) break;
    bool self_closing = false;
    if (starts(xml, i, "<!--")) {
      i = past(xml, i + 4, "-->");
    } else if (starts(xml, i, "<![CDATA[")) {
      i = past(xml, i + 9, "]]>");
    } else if (starts(xml, i, "<?")) {
      i = past(xml, i + 2, "?>");
    } else if (starts(xml, i, "<!")) {
      i = past_tag(xml, i + 2, &self_closing);  // <!DOCTYPE ...>, <!ENTITY ...>
    } else if (starts(xml, i, "</")) {
      if (depth > 0) --depth;
      i = past_tag(xml, i + 2, &self_closing);
    } else {
      i = past_tag(xml, i + 1, &self_closing);
      if (!self_closing && ++depth > deepest) {
        deepest = depth;
        if (deepest > stop) return stop + 1;
      }
    }
  }
  return deepest;
}

}  // namespace innik::detail
