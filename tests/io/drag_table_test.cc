// Drag tables: the two headers, comments and blank lines, and the messages that name the line.
#include "rovbench/io/drag_table.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "test_util.h"

namespace rovbench {
namespace {

using test::ErrorOf;
using test::Near;

class DragTableTest : public ::testing::Test {
 protected:
  // Writes `text` to a file and returns its path.
  std::string Table(const std::string& text) {
    const std::string p = dir_.Path("table.csv");
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  // The message reading `text` gives, without the path prefix.
  std::string Error(const std::string& text) {
    const std::string p = Table(text);
    const std::string e = ErrorOf([&] { ReadDragTable(p); });
    return e.starts_with(p) ? e.substr(p.size()) : e;
  }
  test::TempDir dir_;
};

TEST_F(DragTableTest, ReadsATranslationWithCommentsBlankLinesAndSpaces) {
  const DragTable t = ReadDragTable(
      Table("# surge drag, Fig. 3.9\n\n  speed_m_s , force_N\n0.2,4.8562\n  # a comment between rows\n"
            "-0.4 , -18.1364\r\n\n1e-1,0.5\n"));
  EXPECT_FALSE(t.rotation);
  ASSERT_EQ(t.speed.size(), 3);
  VecX speed(3), force(3);
  speed << 0.2, -0.4, 0.1;
  force << 4.8562, -18.1364, 0.5;
  EXPECT_TRUE(Near(t.speed, speed, 0.0));
  EXPECT_TRUE(Near(t.force, force, 0.0));
}

TEST_F(DragTableTest, ReadsARotation) {
  const DragTable t = ReadDragTable(Table("speed_rad_s,moment_N_m\n0.1,0.067\n0.2,0.248\n0.3,0.542\n"));
  EXPECT_TRUE(t.rotation);
  EXPECT_EQ(t.speed.size(), 3);
  EXPECT_EQ(t.force(2), 0.542);
}

TEST_F(DragTableTest, AMalformedLineIsNamedByItsNumberInTheFile) {
  // Line 5: comments and blank lines count.
  EXPECT_EQ(Error("# c\nspeed_m_s,force_N\n0.2,1\n\n0.4,x\n"), ":5: column 2: 'x' is not a finite number");
  EXPECT_EQ(Error("speed_m_s,force_N\n0.2,1\n # note\n,1\n"), ":4: column 1: '' is not a finite number");
  EXPECT_EQ(Error("speed_m_s,force_N\n0.2,1,3\n"), ":2: 3 cells, expected 2 (speed, force)");
  EXPECT_EQ(Error("speed_m_s,force_N\n0.2\n"), ":2: 1 cells, expected 2 (speed, force)");
  EXPECT_EQ(Error("speed_m_s,force_N\n0.2,1 N\n"), ":2: column 2: '1 N' is not a finite number");
}

TEST_F(DragTableTest, NonFiniteNumbersAreRefused) {
  EXPECT_EQ(Error("speed_m_s,force_N\ninf,1\n"), ":2: column 1: 'inf' is not a finite number");
  EXPECT_EQ(Error("speed_m_s,force_N\n0.1,nan\n"), ":2: column 2: 'nan' is not a finite number");
  EXPECT_EQ(Error("speed_m_s,force_N\n1e999,1\n"), ":2: column 1: '1e999' is not a finite number");
}

TEST_F(DragTableTest, TheHeaderIsOneOfTheTwo) {
  EXPECT_EQ(Error("# CFD\nv,F\n0.1,1\n"),
            ":2: expected the header speed_m_s,force_N or speed_rad_s,moment_N_m, found 'v,F'");
  // A rotation's header with a translation's unit is neither.
  EXPECT_EQ(
      Error("speed_rad_s,force_N\n"),
      ":1: expected the header speed_m_s,force_N or speed_rad_s,moment_N_m, found 'speed_rad_s,force_N'");
  EXPECT_EQ(Error("0.1,1\n"),
            ":1: expected the header speed_m_s,force_N or speed_rad_s,moment_N_m, found '0.1,1'");
}

TEST_F(DragTableTest, EmptyFilesAndTablesWithoutRows) {
  EXPECT_EQ(Error(""), ": empty, expected the header speed_m_s,force_N");
  EXPECT_EQ(Error("# only a comment\n\n"), ": empty, expected the header speed_m_s,force_N");
  EXPECT_EQ(Error("speed_m_s,force_N\n# none yet\n"), ":2: no rows after the header");
  const std::string missing = dir_.Path("missing.csv");
  EXPECT_EQ(ErrorOf([&] { ReadDragTable(missing); }), missing + ": cannot read the drag table");
}

}  // namespace
}  // namespace rovbench
