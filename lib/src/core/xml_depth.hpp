// How deep an XML text nests, found without parsing it (private to the
// library): the URDF loader refuses a deep file before urdfdom's XML parser,
// which recurses once per level, can overflow the stack on it.
#pragma once

#include <cstddef>
#include <string_view>

namespace innik::detail {

// The deepest element nesting of `xml`, or stop + 1 as soon as it exceeds
// `stop`. One pass, no recursion, O(1) memory. Comments, CDATA, processing
// instructions and declarations (<!DOCTYPE ...>) do not nest; quoted
// attribute values may hold '>' and '/'. Malformed text (an unclosed tag) is
// scanned as far as it goes: the parser refuses it afterwards.
std::size_t xml_depth(std::string_view xml, std::size_t stop);

}  // namespace innik::detail
