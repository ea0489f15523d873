#include "drivers/common/text_fields.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace evigrid::drivers {
namespace {

using ::testing::ElementsAre;
using ::testing::IsEmpty;

TEST(SplitBlank, RunsOfSpacesAndTabsSeparateAndNoFieldIsEmpty) {
  EXPECT_THAT(split_blank("  (1.5) \t can0  123#DEAD  "), ElementsAre("(1.5)", "can0", "123#DEAD"));
}

TEST(SplitBlank, CarriageReturnOfACrlfLineIsNotPartOfTheLastField) {
  EXPECT_THAT(split_blank("1418381798001000 1\r"), ElementsAre("1418381798001000", "1"));
}

TEST(SplitBlank, BlankOrEmptyLineHasNoField) {
  EXPECT_THAT(split_blank(""), IsEmpty());
  EXPECT_THAT(split_blank(" \t\r "), IsEmpty());
}

TEST(SplitBlank, OtherSeparatorsStayInsideTheField) {
  EXPECT_THAT(split_blank("a,b;c\vd"), ElementsAre("a,b;c\vd"));
}

}  // namespace
}  // namespace evigrid::drivers
