// xml_depth: the pre-scan that bounds a URDF's nesting before the XML parser
// sees it (issue 26). What does not nest must not count; what nests must.
#include "core/xml_depth.hpp"

#include <gtest/gtest.h>

#include <string>

namespace innik::detail {
namespace {

constexpr std::size_t kNoStop = 1000;

TEST(XmlDepth, CountsElementsNotSelfClosingTags) {
  EXPECT_EQ(xml_depth("", kNoStop), 0u);
  EXPECT_EQ(xml_depth("text only", kNoStop), 0u);
  EXPECT_EQ(xml_depth("<a/>", kNoStop), 0u);
  EXPECT_EQ(xml_depth("<a></a>", kNoStop), 1u);
  EXPECT_EQ(xml_depth("<a><b><c/></b><b/></a>", kNoStop), 2u);
  EXPECT_EQ(xml_depth("<a><b></b><b><c></c></b></a>", kNoStop), 3u);
}

TEST(XmlDepth, CommentsCdataDeclarationsAndQuotesDoNotNest) {
  EXPECT_EQ(xml_depth("<?xml version='1.0'?><!-- <x><y><z> --><a></a>", kNoStop), 1u);
  EXPECT_EQ(xml_depth("<a><![CDATA[<x><y><z>]]></a>", kNoStop), 1u);
  EXPECT_EQ(xml_depth("<!DOCTYPE r [<!ENTITY e '<x><y>'>]><a></a>", kNoStop), 1u);
  // '>' and "/>" inside attribute values neither close nor self-close.
  EXPECT_EQ(xml_depth("<a k='>' j=\"/>\"><b q='/'></b></a>", kNoStop), 2u);
}

TEST(XmlDepth, StopsAsSoonAsTheLimitIsPassed) {
  std::string deep;
  for (int i = 0; i < 1000000; ++i) deep += "<x>";
  EXPECT_EQ(xml_depth(deep, 100), 101u);
  EXPECT_EQ(xml_depth(deep, 2000000), 1000000u);
}

TEST(XmlDepth, MalformedTextIsScannedAsFarAsItGoes) {
  EXPECT_EQ(xml_depth("<a><b", kNoStop), 2u);
  EXPECT_EQ(xml_depth("<a><!-- never closed <b><c>", kNoStop), 1u);
  EXPECT_EQ(xml_depth("</a></a><b></b>", kNoStop), 1u);
  EXPECT_EQ(xml_depth("<a k='never closed><b><c>", kNoStop), 1u);
}

}  // namespace
}  // namespace innik::detail
