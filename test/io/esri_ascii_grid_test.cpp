// ESRI ASCII grids: header variants (corner/centre), no-data cells, and malformed files.
#include "io/esri_ascii_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "test/support/files.hpp"

namespace fieldslam::io {
namespace {

TEST(EsriAsciiGrid, CornerHeaderAndNodata) {
  const AsciiGrid g = ParseEsriAsciiGrid(
      "ncols 3\nNROWS 2\nxllcorner 100\nyllcorner 200\ncellsize 0.5\nNODATA_value -9999\n"
      "1 2 3\n4 -9999 6\n",
      "d.asc");
  EXPECT_EQ(g.cols, 3u);
  EXPECT_EQ(g.rows, 2u);
  EXPECT_DOUBLE_EQ(g.x_left, 100.0);
  EXPECT_DOUBLE_EQ(g.y_top, 201.0);
  ASSERT_EQ(g.values.size(), 6u);
  EXPECT_DOUBLE_EQ(g.values[2], 3.0);
  EXPECT_TRUE(std::isnan(g.values[4]));
}

TEST(EsriAsciiGrid, CenterHeader) {
  const AsciiGrid g = ParseEsriAsciiGrid(
      "ncols 2\nnrows 1\nxllcenter 0.5\nyllcenter 0.5\ncellsize 1\n7 8\n", "c.asc");
  EXPECT_DOUBLE_EQ(g.x_left, 0.0);
  EXPECT_DOUBLE_EQ(g.y_top, 1.0);
}

TEST(EsriAsciiGrid, ErrorsNameTheLine) {
  const std::string head = "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n";
  EXPECT_EQ(
      test::Catch([&] { ParseEsriAsciiGrid(head + "1 2\n3 nan\n", "a.asc"); }).location().line, 7);
  const core::Error few = test::Catch([&] { ParseEsriAsciiGrid(head + "1 2\n3\n", "a.asc"); });
  EXPECT_NE(few.message().find("found 3 values, expected"), std::string::npos);
  EXPECT_NE(test::Catch([&] { ParseEsriAsciiGrid(head + "1 2\n3 4 5\n", "a.asc"); })
                .message()
                .find("more values"),
            std::string::npos);
  EXPECT_NE(
      test::Catch([&] { ParseEsriAsciiGrid("ncols 2\nnrows 2\ncellsize 1\n1 2 3 4\n", "a.asc"); })
          .message()
          .find("missing header key xllcorner"),
      std::string::npos);
  EXPECT_NE(test::Catch([&] {
              ParseEsriAsciiGrid(
                  "ncols 0\nnrows 2\nxllcorner 0\nyllcorner 0\n"
                  "cellsize 1\n1\n",
                  "a.asc");
            })
                .message()
                .find("ncols must be a positive integer"),
            std::string::npos);
}

// Found by fuzz/targets/esri_grid.cpp: the header alone used to size the allocation, so a
// 100-byte file asking for 2^48 rows aborted in operator new instead of a kInput error.
TEST(EsriAsciiGrid, HugeHeaderCountsAreInputErrors) {
  const std::string huge =
      "NCOLS 2\nNROWS 288888888888888\nXLLCENTER 0\nYLLCENTER 0\nCELLSIZE 1\n1.5e2 2\n";
  const core::Error few = test::Catch([&] { ParseEsriAsciiGrid(huge, "h.asc"); });
  EXPECT_EQ(few.kind(), core::ErrorKind::kInput);
  EXPECT_NE(few.message().find("found 2 values, expected"), std::string::npos);
  const core::Error overflow = test::Catch([&] {
    ParseEsriAsciiGrid(
        "ncols 4294967296\nnrows 4294967296\nxllcorner 0\nyllcorner 0\ncellsize 1\n1\n", "o.asc");
  });
  EXPECT_EQ(overflow.location().line, 2);
  EXPECT_NE(overflow.message().find("does not fit"), std::string::npos);
}

}  // namespace
}  // namespace fieldslam::io
