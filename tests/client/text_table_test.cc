#include "client/text_table.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

namespace hxdem::cli {
namespace {

TEST(TextTableTest, AlignsNumbersRightAndTextLeft) {
  TextTable t({"region", "vz"});
  t.AddRow({"MFRC", "6.50"});
  t.AddRow({"BL", "-12.25"});
  EXPECT_EQ(t.Render(),
            "region      vz\n"
            "--------------\n"
            "MFRC      6.50\n"
            "BL      -12.25\n");
}

// "±" is two bytes and one column: widths count characters.
TEST(TextTableTest, WidthsCountCharactersNotBytes) {
  TextTable t({"region", "vz"});
  t.AddRow({"MFRC", "-6.00 ± 0.50"});
  t.AddRow({"BL", "-5.6"});
  EXPECT_EQ(t.Render(),
            "region  vz\n"
            "--------------------\n"
            "MFRC    -6.00 ± 0.50\n"
            "BL      -5.6\n");
}

TEST(TextTableTest, ShortRowsArePadded) {
  TextTable t({"a", "b", "c"});
  t.AddRow({"x"});
  EXPECT_EQ(t.Render(), "a  b  c\n-------\nx\n");
}

TEST(TextTableTest, PlaceholdersAloneDoNotRightAlign) {
  TextTable t({"phase", "done"});
  t.AddRow({"-", "-"});
  t.AddRow({"x", "n/a"});
  EXPECT_EQ(t.Render(), "phase  done\n-----------\n-      -\nx      n/a\n");
}

TEST(TextTableTest, LooksNumeric) {
  EXPECT_TRUE(LooksNumeric("1.2e-4"));
  EXPECT_TRUE(LooksNumeric("53.6%"));
  EXPECT_TRUE(LooksNumeric("n/a"));
  EXPECT_FALSE(LooksNumeric("No. 5"));
  EXPECT_FALSE(LooksNumeric(""));
  EXPECT_FALSE(LooksNumeric("%"));
}

TEST(CsvTest, QuotesOnlyWhenNeeded) {
  EXPECT_EQ(CsvField("plain"), "plain");
  EXPECT_EQ(CsvField("No. 1, wall"), "\"No. 1, wall\"");
  EXPECT_EQ(CsvField("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(CsvField("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(CsvLine({"a", "b,c", ""}), "a,\"b,c\",\n");
}

TEST(NumberFormatTest, FixedAndExact) {
  EXPECT_EQ(FormatFixed(6.4999, 2), "6.50");
  EXPECT_EQ(FormatFixed(std::nan(""), 2), "n/a");
  EXPECT_EQ(FormatFixed(-1e-7, 4), "0.0000");  // no "-0.0000"
  EXPECT_EQ(FormatFixed(-0.5, 1), "-0.5");
  EXPECT_EQ(FormatSignificant(4.293578064804426e-05, 4), "4.294e-05");
  EXPECT_EQ(FormatSignificant(2000, 6), "2000");
  EXPECT_EQ(FormatExact(0.1), "0.1");
  EXPECT_EQ(FormatExact(6.3e-4), "0.00063");
  EXPECT_EQ(FormatExact(std::nan("")), "nan");
}

}  // namespace
}  // namespace hxdem::cli
