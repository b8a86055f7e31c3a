// Status: the value every fallible call returns.
#include <gtest/gtest.h>

#include <cstring>

#include "urbanflight/core/status.hpp"

namespace urbanflight {

TEST(Status, DefaultIsOk) {
  Status s;
  EXPECT_TRUE(s.is_ok());
  EXPECT_EQ(s.code(), StatusCode::kOk);
  EXPECT_STREQ(s.message(), "");
}

TEST(Status, InvalidNamesFieldAndValue) {
  Status s = Status::invalid("mass_kg", -2.5, "must be finite and > 0");
  EXPECT_FALSE(s.is_ok());
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(std::strstr(s.message(), "mass_kg"), nullptr);
  EXPECT_NE(std::strstr(s.message(), "-2.5"), nullptr);
}

TEST(Status, LongMessagesAreTruncatedNotOverflowed) {
  std::string longfield(1000, 'x');
  Status s = Status::make(StatusCode::kNumerical, "%s", longfield.c_str());
  EXPECT_EQ(std::strlen(s.message()), Status::kMessageCapacity - 1);
}

TEST(Status, EveryCodeHasAName) {
  for (StatusCode c : {StatusCode::kOk, StatusCode::kInvalidInput, StatusCode::kInfeasible,
                       StatusCode::kNotConverged, StatusCode::kNumerical})
    EXPECT_STRNE(to_string(c), "unknown");
}

}  // namespace urbanflight
