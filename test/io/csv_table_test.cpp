// CSV tables with a header row: parsing, and the errors that name file:line:column.
#include "io/csv_table.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "test/support/files.hpp"

namespace fieldslam::io {
namespace {

TEST(CsvTable, HeaderRowsCommentsAndCrlf) {
  const CsvTable t = ParseCsvTable(
      "# canal widths\r\nsegment, width ,height\r\n\r\n"
      "a,1.5,0.4\r\n# skipped\r\nb, 2 ,0.5\r\n",
      "w.csv");
  ASSERT_EQ(t.header, (std::vector<std::string>{"segment", "width", "height"}));
  EXPECT_EQ(t.header_line, 2);
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.lines, (std::vector<std::int64_t>{4, 6}));
  EXPECT_EQ(t.NumericColumn("width"), (std::vector<double>{1.5, 2.0}));
}

TEST(CsvTable, ErrorsNameTheCell) {
  const CsvTable t = ParseCsvTable("width,height\n1,2\nnan,3\n", "w.csv");
  const core::Error nan = test::Catch([&] { t.NumericColumn("width"); });
  EXPECT_EQ(nan.location().line, 3);
  EXPECT_EQ(nan.location().column, 1);
  EXPECT_NE(std::string(nan.what()).find("w.csv:3:1"), std::string::npos) << nan.what();
  const core::Error typo = test::Catch([&] { t.NumericColumn("widht"); });
  EXPECT_NE(typo.message().find("did you mean 'width'"), std::string::npos) << typo.message();
  const core::Error cells = test::Catch([&] { ParseCsvTable("a,b\n1,2,3\n", "x.csv"); });
  EXPECT_EQ(cells.location().line, 2);
  EXPECT_NE(cells.message().find("expected 2"), std::string::npos);
  EXPECT_EQ(test::Catch([&] { ParseCsvTable("# only\n\n", "e.csv"); }).kind(),
            core::ErrorKind::kInput);
  EXPECT_EQ(test::Catch([&] { ParseCsvTable("a,a\n", "d.csv"); }).location().line, 1);
}

}  // namespace
}  // namespace fieldslam::io
