// Loading refuses model files whose values are finite doubles but overflow
// the float network (issue 17, case 5): before, they loaded and solved to
// NaN joints with exit status 0.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "innik/core/file_error.hpp"
#include "innik/model/model.hpp"
#include "overflow_models.hpp"

namespace innik {
namespace {

const std::string kCommitted = std::string(INNIK_SOURCE_DIR) + "/models/planar4-expost.innik";

TEST(ModelFloatRange, CommittedModelLoads) { EXPECT_NO_THROW(load_model(kCommitted)); }

TEST(ModelFloatRange, OverflowingModelsAreRefusedNamingThePart) {
  const IkModel base = load_model(kCommitted);
  const auto variants = testing_support::float_overflow_models(base);
  ASSERT_EQ(variants.size(), 4u);
  for (const auto& [name, model] : variants) {
    SCOPED_TRACE(name);
    const std::string bytes = encode_model(model);  // finite doubles: encodable
    try {
      decode_model(bytes, name + ".innik");
      ADD_FAILURE() << name << " loaded";
    } catch (const FileError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("overflow the float network"));
      const char* part = name.rfind("density", 0) == 0 ? "density"
                         : name.rfind("links", 0) == 0 ? "robot"
                                                       : "inn";
      EXPECT_THAT(e.what(), ::testing::HasSubstr(part));
    }
  }
}

}  // namespace
}  // namespace innik
