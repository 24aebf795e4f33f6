// Numbers as text: the shortest text that reads back, and the command line's number lists.
#include <gtest/gtest.h>

#include <cstdlib>

#include "core/util/error.h"
#include "core/util/number_text.h"

namespace surf4 {
namespace {

TEST(NumberText, ShortestTextReadsBackAndWritesWholeNumbersPlainly) {
  EXPECT_EQ(shortest_text(60), "60");  // not 6e+01
  EXPECT_EQ(shortest_text(16384), "16384");
  EXPECT_EQ(shortest_text(0.15), "0.15");
  EXPECT_EQ(shortest_text(-0.0), "-0");
  EXPECT_EQ(shortest_text(1e300), "1e+300");
  for (double v : {0.1, 1.0 / 3.0, 1e-310, -2.5e-7, 123456789.125, 1e15, 4294967308.0})
    EXPECT_EQ(std::strtod(shortest_text(v).c_str(), nullptr), v) << shortest_text(v);
}

TEST(NumberText, ListsParseAndBadItemsNameTheOption) {
  EXPECT_EQ(parse_numbers("1, 2,3", "--x"), (std::vector<double>{1, 2, 3}));
  try {
    parse_numbers("1,abc", "--center");
    ADD_FAILURE() << "accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("--center: 'abc' is not a number"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_numbers("1e400", "--x"), UsageError);
  EXPECT_THROW(parse_numbers("", "--x"), UsageError);
  EXPECT_EQ(parse_numbers("1e-310", "--x")[0], 1e-310);
}

}  // namespace
}  // namespace surf4
