#include "clients/radish/json_line.h"

#include <cmath>
#include <limits>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace radish::cli {
namespace {

TEST(JsonLine, MembersInOrderWithRadishsSeparators) {
  const Json v = {{"b", 1},
                  {"a", "x"},
                  {"list", Json::array({1, 2.5, true})},
                  {"empty", Json::object()},
                  {"nested", {{"z", nullptr}}}};
  EXPECT_EQ(JsonLine(v),
            "{\"b\": 1, \"a\": \"x\", \"list\": [1, 2.5, true], \"empty\": {}, "
            "\"nested\": {\"z\": null}}");
}

TEST(JsonLine, EscapesQuotesBackslashesAndControlCharacters) {
  const Json v = {{"id", "a\"b\\c\nd\te\x01"}, {"k\"ey", 0}};
  EXPECT_EQ(JsonLine(v),
            "{\"id\": \"a\\\"b\\\\c\\nd\\te\\u0001\", \"k\\\"ey\": 0}");
  EXPECT_EQ(Json::parse(JsonLine(v)), v);
}

TEST(JsonLine, BytesThatAreNotUtf8BecomeReplacementCharacters) {
  EXPECT_EQ(JsonLine(Json("caf\xe9")), "\"caf\xef\xbf\xbd\"");
  EXPECT_EQ(JsonLine(Json("caf\xc3\xa9")), "\"caf\xc3\xa9\"");  // UTF-8 kept
}

TEST(JsonLine, NumbersRoundTripAndNonFiniteIsNull) {
  EXPECT_EQ(JsonLine(Json(0.1)), "0.1");
  EXPECT_EQ(JsonLine(Json(0.123456789012345678)), "0.12345678901234568");
  EXPECT_EQ(JsonLine(Json(std::numeric_limits<double>::quiet_NaN())), "null");
  EXPECT_EQ(JsonLine(Json(std::numeric_limits<double>::infinity())), "null");
  EXPECT_EQ(JsonLine(Json(uint64_t{18446744073709551615u})),
            "18446744073709551615");
}

TEST(ShortestDouble, PrintsAFloatByItsShortestDigits) {
  EXPECT_EQ(JsonLine(Json(ShortestDouble(0.1f))), "0.1");
  EXPECT_EQ(static_cast<float>(ShortestDouble(0.1f)), 0.1f);
  EXPECT_EQ(JsonLine(Json(ShortestDouble(1e-7f))), "1e-07");
  EXPECT_TRUE(std::isnan(ShortestDouble(std::nanf(""))));
}

}  // namespace
}  // namespace radish::cli
