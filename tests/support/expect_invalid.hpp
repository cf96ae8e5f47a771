// Asserts that f throws std::invalid_argument whose message names `arg`
// (the project's rule for bad arguments).
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <stdexcept>
#include <string>

namespace innik::testing {

inline void expect_invalid(const std::function<void()>& f, const std::string& arg) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one naming " << arg;
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr(arg));
  }
}

}  // namespace innik::testing
