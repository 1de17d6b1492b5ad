// mot3d paper (pipeline/paper.hpp): the AB3DMOT paper's KITTI val tables rerun on the shared data.

#include "mot3d/pipeline/paper.hpp"

#include <map>
#include <set>

#include <gtest/gtest.h>

#include "mot3d/io/parse_error.hpp"
#include "test_support.hpp"

namespace mot3d {
namespace {

const PaperRow& row(const PaperTable& t, const std::string& label) {
  for (const PaperRow& r : t.rows) {
    if (r.label == label) return r;
  }
  throw std::logic_error("no row " + label);
}

TEST(Paper, EveryCellOfThePapersTablesIsHeldAndMatchesButWhereThePaperDiffersFromItsCode) {
  MOT3D_REQUIRE_DATA(data);
  PaperRequest request;
  request.kitti = data / "kitti";
  request.threads = 2;
  const PaperResult result = run_paper(request);
  ASSERT_EQ(result.tables.size(), 3u);
  EXPECT_EQ(result.unexpected_differences(), 0) << format_paper(result);

  // Every cell the paper prints is held (Table I 7 columns, Table II 4, Table IV 9), and each one equals
  // mot3d's figure but for the cells of three rows where the paper's code gives mot3d's.
  const std::map<std::string, std::set<std::size_t>> paper_differs{
      {"Pedestrian, 3D IoU 0.5", {0, 1, 2, 3}}, {"(g) F_min 1", {0, 1, 3, 7}}, {"(i) Age_max 1", {0}}};
  std::size_t held = 0;
  for (const PaperTable& t : result.tables) {
    for (const PaperRow& r : t.rows) {
      ASSERT_EQ(r.cells.size(), t.columns.size()) << r.label;
      const auto it = paper_differs.find(r.label);
      for (std::size_t c = 0; c < r.cells.size(); ++c) {
        SCOPED_TRACE(r.label + " " + t.columns[c]);
        ASSERT_TRUE(r.cells[c].paper.has_value());
        const bool excused = it != paper_differs.end() && it->second.contains(c);
        EXPECT_EQ(r.cells[c].differs(t.is_count(c)), excused);
        EXPECT_EQ(r.cells[c].paper_differs_from_code, excused);
        ++held;
      }
    }
  }
  EXPECT_EQ(held, 3u * 7 + 4u * 4 + 9u * 9);
  EXPECT_EQ(result.tables[0].columns.size(), 7u);
  EXPECT_EQ(result.tables[1].columns.size(), 4u);

  const PaperTable& t1 = result.tables[0];
  EXPECT_NEAR(row(t1, "3D IoU 0.7").cells[0].mot3d, 69.81, 0.005);
  EXPECT_EQ(row(t1, "3D IoU 0.5").cells[6].mot3d, 51.0);  // FRAG
  EXPECT_NEAR(row(result.tables[1], "Pedestrian, 3D IoU 0.5").cells[0].mot3d, 70.22, 0.005);

  // Table IV: the paper's rows (c)-(k), (k) the full system (Table I's first row); no Age_max 5 row.
  const PaperTable& t4 = result.tables[2];
  ASSERT_EQ(t4.columns.back(), "FN");
  ASSERT_EQ(t4.rows.size(), 9u);
  EXPECT_EQ(t4.rows.front().label, "(c) with angular velocity");
  EXPECT_EQ(t4.rows.back().label, "(k) the full system");
  for (std::size_t c = 0; c < 7; ++c) EXPECT_EQ(t4.rows.back().cells[c].mot3d, t1.rows[0].cells[c].mot3d);
  EXPECT_EQ(row(t4, "(g) F_min 1").cells[7].mot3d, 481.0);
  EXPECT_NEAR(row(t4, "(i) Age_max 1").cells[0].mot3d, 90.97, 0.005);
  EXPECT_EQ(t4.notes.size(), 3u);  // (a) and (b) left out, and what the other rows are

  const std::string text = format_paper(result);
  EXPECT_NE(text.find("70.22*"), std::string::npos) << text;
  EXPECT_NE(text.find("481*"), std::string::npos) << text;
  EXPECT_EQ(text.find("Age_max 5"), std::string::npos) << text;
  EXPECT_EQ(text.find("cell(s) differ"), std::string::npos) << text;
}

TEST(Paper, CellsCompareAsPrinted) {
  PaperCell c{93.2849, 93.28, false};
  EXPECT_FALSE(c.differs(false));
  c.mot3d = 93.2851;
  EXPECT_TRUE(c.differs(false));
  PaperCell n{797.0, 797.0, false};
  EXPECT_FALSE(n.differs(true));
  PaperCell unknown{1.0, std::nullopt, false};
  EXPECT_FALSE(unknown.differs(false));
}

TEST(Paper, AMissingRootIsAParseError) {
  testing::TempDir dir;
  PaperRequest request;
  request.kitti = dir.path();
  EXPECT_THROW((void)run_paper(request), io::ParseError);
  request.threads = 0;
  EXPECT_THROW((void)run_paper(request), std::invalid_argument);
}

}  // namespace
}  // namespace mot3d
