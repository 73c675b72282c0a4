// Nastran readers: a real Simcenter Nastran SOL 103 f06, f06 text with page breaks inside the
// tables, punch files, GRID entries, and one test per malformed-file case.
//
// tests/data/nastran/beam_modes.f06 (a copy of shared/data/nastran) (+ beam_modes.dat, cbar_cbeam.blk) comes from the
// pyNastran project's test models (models/beam_modes/), BSD-3-Clause licence, copyright (c)
// 2011-2026 Steven Doyle: a real Simcenter Nastran 2019.2 normal-modes run of a bar/beam model
// (12 grids, 10 modes).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "beamsense/fe/fe.hpp"
#include "error_message.hpp"
#include "fe_synthetic.hpp"

namespace beamsense {
namespace {

using testing::error_message;

const std::filesystem::path kData = BEAMSENSE_SOURCE_DIR "/tests/data/nastran";

std::string replace_first(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(FeNastranF06, RealSimcenterNastranRun) {
  const std::filesystem::path f06 = kData / "beam_modes.f06";
  if (!std::filesystem::exists(f06)) GTEST_SKIP() << "sample data not present: " << f06;
  const FeModel m = read_f06(f06);
  EXPECT_EQ(m.format, FeFormat::f06);
  // Coordinates from the sorted bulk data echo (ECHO = SORT).
  ASSERT_TRUE(m.has_coordinates);
  ASSERT_EQ(m.nodes.size(), 12u);
  EXPECT_DOUBLE_EQ(m.nodes[m.node_index(2)].x(0), 1.0);
  EXPECT_DOUBLE_EQ(m.nodes[m.node_index(11)].x(0), 10.0);
  EXPECT_DOUBLE_EQ(m.nodes[m.node_index(12)].x(0), 5.49607);

  // Every eigenvector table read, each a mode with its frequency = sqrt(eigenvalue) / 2 pi.
  ASSERT_EQ(m.steps.size(), 10u);
  ASSERT_EQ(m.modes().size(), 10u);
  for (const FeStep& s : m.steps) {
    EXPECT_EQ(s.analysis, FeAnalysis::frequency);
    ASSERT_EQ(s.displacement.cols(), 6) << "mode " << s.mode;
    EXPECT_TRUE(s.displacement.allFinite()) << "mode " << s.mode;
    EXPECT_NEAR(s.frequency_hz, std::sqrt(s.eigenvalue) / (2 * std::numbers::pi), 2e-6 * s.frequency_hz);
  }
  // The first rows of the eigenvalue table (data/README.md).
  EXPECT_DOUBLE_EQ(m.steps[0].eigenvalue, 8.232777e6);
  EXPECT_DOUBLE_EQ(m.steps[0].frequency_hz, 4.566603e2);
  EXPECT_DOUBLE_EQ(m.steps[2].eigenvalue, 2.824056e8);
  EXPECT_DOUBLE_EQ(m.steps[2].frequency_hz, 2.674588e3);
  EXPECT_DOUBLE_EQ(m.steps[4].eigenvalue, 4.989076e8);
  EXPECT_DOUBLE_EQ(m.steps[4].frequency_hz, 3.554923e3);
  EXPECT_DOUBLE_EQ(m.steps[0].generalized_mass, 8.801022e-3);
  EXPECT_DOUBLE_EQ(m.steps[0].generalized_stiffness, 7.245685e4);
  // Eigenvector values, first and last table.
  const int g11 = m.node_index(11);
  EXPECT_DOUBLE_EQ(m.steps[0].displacement(g11, 1), -1.784742e-1);
  EXPECT_DOUBLE_EQ(m.steps[0].displacement(g11, 2), 1.0);
  EXPECT_DOUBLE_EQ(m.steps[0].displacement(g11, 4), -1.388265e-1);
  EXPECT_DOUBLE_EQ(m.steps[9].displacement(g11, 4), 1.0);
  EXPECT_DOUBLE_EQ(m.steps[9].displacement(g11, 5), 9.569825e-1);
  EXPECT_DOUBLE_EQ(m.steps[9].displacement(m.node_index(3), 1), -9.248814e-1);
}

TEST(FeNastranF06, GeometryFromTheBulkDataDeck) {
  const std::filesystem::path dat = kData / "beam_modes.dat";
  if (!std::filesystem::exists(dat)) GTEST_SKIP() << "sample data not present: " << dat;
  // beam_modes.dat holds its GRIDs in INCLUDE 'cbar_cbeam.blk'.
  const std::vector<FeNode> grids = read_nastran_grids(dat);
  ASSERT_EQ(grids.size(), 12u);
  EXPECT_EQ(grids[11].id, 12);
  EXPECT_DOUBLE_EQ(grids[11].x(0), 5.49607);
  const FeModel m = read_f06(kData / "beam_modes.f06", dat);
  EXPECT_EQ(m.nodes.size(), 12u);
  EXPECT_EQ(m.modes().size(), 10u);
}

testing::SynthModel small_model() {
  testing::SynthModel sm;
  sm.length = 1.0;
  sm.nodes = testing::beam_nodes(testing::uniform(1.0, 6), 0.08, 0.02, 3, 2);
  sm.modes = {{12.5, testing::bending(1.0, 0, true)},
              {61.25, testing::bending(1.0, 0, false)},
              {78.3, testing::bending(1.0, 1, true)},
              {400.0, testing::torsion(1.0, 0)}};
  return sm;
}

TEST(FeNastranF06, TablesAcrossPageBreaks) {
  const testing::SynthModel sm = small_model();
  const std::string text = testing::f06_text(sm, 9);  // a page break every 9 lines: mid-table everywhere
  ASSERT_GT(std::count(text.begin(), text.end(), '\n'), 100);
  const FeModel m = parse_f06(text, "paged.f06");
  ASSERT_TRUE(m.has_coordinates);
  ASSERT_EQ(m.nodes.size(), sm.nodes.size());
  ASSERT_EQ(m.modes().size(), sm.modes.size());
  for (std::size_t i = 0; i < sm.modes.size(); ++i) {
    const FeStep& s = *m.modes()[i];
    EXPECT_EQ(s.mode, static_cast<int>(i + 1));
    EXPECT_NEAR(s.frequency_hz, sm.modes[i].frequency_hz, 1e-6 * sm.modes[i].frequency_hz);
    const Eigen::Matrix3Xd d = sm.displacement(i);
    ASSERT_TRUE(s.displacement.allFinite()) << "mode " << i + 1 << ": a grid row was lost at a page break";
    EXPECT_LE((s.displacement.leftCols(3).transpose() - d).cwiseAbs().maxCoeff(), 1e-6 * d.cwiseAbs().maxCoeff());
  }
  for (std::size_t k = 0; k < sm.nodes.size(); ++k)
    EXPECT_LE((m.nodes[k].x - sm.nodes[k]).norm(), 1e-6) << "grid " << k + 1;
}

TEST(FeNastranF06, WithoutEchoHasNoCoordinates) {
  std::string text = testing::f06_text(small_model(), 60);
  text = replace_first(text, "S O R T E D   B U L K   D A T A   E C H O", "(echo removed)");
  const FeModel m = parse_f06(text, "noecho.f06");
  EXPECT_FALSE(m.has_coordinates);
  EXPECT_EQ(m.nodes.size(), small_model().nodes.size());
  EXPECT_TRUE(std::isnan(m.nodes[0].x(0)));
  EXPECT_EQ(m.modes().size(), 4u);
}

// ---- punch -------------------------------------------------------------------------------

/// An 80-column punch record: text padded to 72 columns and the line counter in 73-80.
std::string rec(const std::string& text, int& n) { return fmt::format("{:<72}{:8d}\n", text, ++n); }

std::string punch() {
  int n = 0;
  std::string s;
  const auto header = [&](const std::string& what, const std::string& mode) {
    s += rec("$TITLE   = PUNCH TEST", n) + rec("$SUBTITLE= MODES", n) + rec("$LABEL   =", n) + rec(what, n) +
         rec("$REAL OUTPUT", n) + rec("$SUBCASE ID =           1", n);
    if (!mode.empty()) s += rec(mode, n);
  };
  const auto grid = [&](int id, const std::array<double, 6>& v) {
    s += rec(fmt::format("{:10d}       G{:18.6E}{:18.6E}{:18.6E}", id, v[0], v[1], v[2]), n);
    s += rec(fmt::format("-CONT-            {:18.6E}{:18.6E}{:18.6E}", v[3], v[4], v[5]), n);
  };
  header("$EIGENVECTOR", "$EIGENVALUE =  6.1685028E+03  MODE =     1");
  grid(1, {0, 0, 0, 0, 0, 0});
  grid(2, {0, 0, 0.5, 0, -1.25, 0});
  grid(3, {0, 0, 1.0, 0, -1.5, 0});
  header("$ELEMENT FORCES", "$EIGENVALUE =  6.1685028E+03  MODE =     1");
  s += rec("         1              1.146587E+05      7.685664E+05      1.001748E+05", n);
  s += rec("-CONT-                  6.714796E+05      1.448392E+04      9.708680E+04", n);
  header("$EIGENVECTOR", "$EIGENVALUE =  2.4674011E+05  MODE =     2");
  grid(1, {0, 0, 0, 0, 0, 0});
  grid(2, {0, 0.7, 0, 0, 0, 1.1});
  grid(3, {0, -1.0, 0, 0, 0, -0.25});
  return s;
}

TEST(FeNastranPch, EigenvectorsWithGeometry) {
  // Bulk data with free-field, small-field and large-field GRID entries.
  const std::string bulk =
      "$ grids of the punch test\n"
      "GRID,1,,0.,0.,0.\n"
      "GRID           2       0     0.5     0.0     0.0       0\n"
      "GRID*                  3               0             1.0             0.0+G3\n"
      "*G3                  0.0               0\n";
  const auto geometry = testing::write_temp("punch.bdf", bulk);
  const auto path = testing::write_temp("modes.pch", punch());
  const FeModel m = read_pch(path, geometry);
  EXPECT_EQ(m.format, FeFormat::pch);
  ASSERT_TRUE(m.has_coordinates);
  ASSERT_EQ(m.nodes.size(), 3u);
  EXPECT_DOUBLE_EQ(m.nodes[2].x(0), 1.0);
  ASSERT_EQ(m.modes().size(), 2u);
  const FeStep& m1 = *m.modes()[0];
  const FeStep& m2 = *m.modes()[1];
  EXPECT_DOUBLE_EQ(m1.eigenvalue, 6.1685028e3);
  EXPECT_NEAR(m1.frequency_hz, std::sqrt(6.1685028e3) / (2 * std::numbers::pi), 1e-12);
  EXPECT_DOUBLE_EQ(m1.displacement(2, 2), 1.0);
  EXPECT_DOUBLE_EQ(m1.displacement(1, 4), -1.25);
  EXPECT_DOUBLE_EQ(m2.displacement(1, 1), 0.7);
  EXPECT_DOUBLE_EQ(m2.displacement(2, 5), -0.25);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_NE(m.warnings[0].find("punch table 'ELEMENT FORCES' is not used by beamsense; skipped"), std::string::npos)
      << m.warnings[0];
  // Without geometry: results only.
  const FeModel bare = read_pch(path);
  EXPECT_FALSE(bare.has_coordinates);
  EXPECT_EQ(bare.nodes.size(), 3u);
}

// Found by fuzz/fuzz_pch.cpp: a second $DISPLACEMENTS table (a second static subcase) moved
// the static cases (vector growth) while the reader still pointed at the first one, so its
// rows went to freed memory (ASan: heap-use-after-free) instead of the second case. Fails on
// the old code (under the sanitizers a use after free; without, the second case has no rows).
TEST(FeNastranPch, TwoStaticSubcasesEachKeepTheirRows) {
  int n = 0;
  std::string s;
  // One title, then the subcases' tables one after the other (no $TITLE between them).
  s += rec("$TITLE   = STATICS", n) + rec("$SUBTITLE= LOADS", n) + rec("$LABEL   =", n);
  for (int subcase = 1; subcase <= 3; ++subcase) {
    s += rec("$DISPLACEMENTS", n) + rec("$REAL OUTPUT", n) + rec(fmt::format("$SUBCASE ID = {:11d}", subcase), n);
    for (int id = 1; id <= 3; ++id) {
      s += rec(fmt::format("{:10d}       G{:18.6E}{:18.6E}{:18.6E}", id, 0.0, 0.0, 0.1 * id * subcase), n);
      s += rec(fmt::format("-CONT-            {:18.6E}{:18.6E}{:18.6E}", 0.0, -0.01 * subcase, 0.0), n);
    }
  }
  const FeModel m = parse_pch(s, "statics.pch");
  ASSERT_EQ(m.steps.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(m.steps[k].displacement.rows(), 3) << k;
    EXPECT_DOUBLE_EQ(m.steps[k].displacement(2, 2), 0.3 * (k + 1)) << k;
    EXPECT_DOUBLE_EQ(m.steps[k].displacement(0, 4), -0.01 * (k + 1)) << k;
  }
  ASSERT_NE(m.last_static(), nullptr);
  EXPECT_DOUBLE_EQ(m.last_static()->displacement(1, 2), 0.6);
}

// ---- one test per malformed-file case ----------------------------------------------------

TEST(FeNastranErrors, ModeTableCountMismatch) {
  std::string text = testing::f06_text(small_model(), 60);
  // Drop the eigenvalue row of mode 4: eigenvector NO. 4 has no eigenvalue.
  const std::size_t row = text.find("\n        4         4");
  ASSERT_NE(row, std::string::npos);
  text.erase(row, text.find('\n', row + 1) - row);
  const std::string msg = error_message([&] { parse_f06(text, "count.f06"); });
  EXPECT_NE(msg.find("eigenvector number 4 has no row in the REAL EIGENVALUES table"), std::string::npos) << msg;
  EXPECT_NE(msg.find("(mode table count mismatch)"), std::string::npos) << msg;
}

TEST(FeNastranErrors, MissingEigenvalueTable) {
  const std::string text = replace_first(testing::f06_text(small_model(), 60), "R E A L   E I G E N V A L U E S", "");
  const std::string msg = error_message([&] { parse_f06(text, "noeig.f06"); });
  EXPECT_NE(msg.find("eigenvector tables but no REAL EIGENVALUES table"), std::string::npos) << msg;
}

TEST(FeNastranErrors, NoTablesAtAll) {
  const std::string msg = error_message([&] { parse_f06("1 TITLE  PAGE 1\n\n0\n just a log\n", "empty.f06"); });
  EXPECT_NE(msg.find("empty.f06:4: no REAL EIGENVALUES table and no REAL EIGENVECTOR tables; expected the printed "
                     "output of a Nastran SOL 103"),
            std::string::npos)
      << msg;
}

TEST(FeNastranErrors, EigenvectorForAGridNotInTheModel) {
  const testing::SynthModel sm = small_model();
  std::vector<FeNode> geometry;
  for (std::size_t k = 0; k + 1 < sm.nodes.size(); ++k) geometry.push_back(FeNode{static_cast<long long>(k + 1), sm.nodes[k]});
  const std::string msg = error_message([&] { parse_f06(testing::f06_text(sm, 60), "grid.f06", &geometry); });
  EXPECT_NE(msg.find(fmt::format("the eigenvector of mode 1 gives grid {}, which is not in the model's GRID entries",
                                 sm.nodes.size())),
            std::string::npos)
      << msg;
}

TEST(FeNastranErrors, BadNumberInEigenvector) {
  std::string text = testing::f06_text(small_model(), 60);
  const std::size_t at = text.find("      G   ", text.find("E I G E N V E C T O R"));
  text.replace(text.find('E', at + 12) - 8, 3, "1.x");
  const std::string msg = error_message([&] { parse_f06(text, "num.f06"); });
  EXPECT_NE(msg.find("num.f06:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("bad eigenvector row"), std::string::npos) << msg;
}

TEST(FeNastranErrors, EigenvectorHeaderDisagreesWithTable) {
  std::string text = testing::f06_text(small_model(), 60);
  const std::size_t at = text.find("      EIGENVALUE = ");
  text.replace(at + 19, 13, fmt::format("{:13.6E}", 1234.5));
  const std::string msg = error_message([&] { parse_f06(text, "hdr.f06"); });
  EXPECT_NE(msg.find("the eigenvector of mode 1 is printed with EIGENVALUE = 1234.5"), std::string::npos) << msg;
}

TEST(FeNastranErrors, PunchGridWithoutContinuation) {
  std::string text = punch();
  const std::size_t cont = text.find("-CONT-");
  text.erase(cont, text.find('\n', cont) + 1 - cont);
  const std::string msg = error_message([&] { parse_pch(text, "cont.pch"); });
  EXPECT_NE(msg.find("cont.pch:9: grid 1 (line 8) has no -CONT- record with R1 R2 R3"), std::string::npos) << msg;
}

// Pins: a punch file cut inside a table header (no record after it) lost that mode with exit 0;
// it is an error at the header's first line.
TEST(FeNastranErrors, PunchCutInsideATableHeader) {
  const std::string full = punch();
  const std::size_t third = full.find("$TITLE", full.find("$ELEMENT FORCES"));
  ASSERT_NE(third, std::string::npos);
  const auto line_of = [&](std::size_t pos) { return 1 + std::count(full.begin(), full.begin() + pos, '\n'); };
  const std::size_t cut_at = full.find("$SUBCASE", third);  // after $REAL OUTPUT of the mode-2 header
  for (const std::size_t end : {cut_at, full.find('\n', full.find("MODE =     2")) + 1}) {
    const std::string msg = error_message([&] { parse_pch(full.substr(0, end), "cut.pch"); });
    EXPECT_NE(msg.find(fmt::format("cut.pch:{}: the file ends inside the table header that starts here, before any "
                                   "data record",
                                   line_of(third))),
              std::string::npos)
        << msg;
  }
  EXPECT_EQ(parse_pch(full, "full.pch").modes().size(), 2u);  // the whole file: both modes
}

// Pins: an all-zero eigenvector was read and then dropped by the classification (fewer modes,
// exit 0); it is an error at the mode's first grid record.
TEST(FeNastranErrors, PunchZeroEigenvector) {
  std::string text = punch();
  const std::size_t begin = text.find("$EIGENVECTOR"), end = text.find("$ELEMENT FORCES");
  std::string block = text.substr(begin, end - begin);
  for (const char* v : {"5.000000E-01", "-1.250000E+00", "1.000000E+00", "-1.500000E+00"})
    for (std::size_t at; (at = block.find(v)) != std::string::npos;) {
      const std::string zero = v[0] == '-' ? " 0.000000E+00" : "0.000000E+00";
      block.replace(at, std::string(v).size(), zero);
    }
  text.replace(begin, end - begin, block);
  const std::string msg = error_message([&] { parse_pch(text, "z.pch"); });
  EXPECT_NE(msg.find("z.pch:8: the eigenvector of mode 1 is zero at every grid; expected a mode shape with non-zero "
                     "displacements"),
            std::string::npos)
      << msg;
}

TEST(FeNastranErrors, PunchBadNumber) {
  const std::string text = replace_first(punch(), "5.000000E-01", "5.0000q0E-01");
  const std::string msg = error_message([&] { parse_pch(text, "bad.pch"); });
  EXPECT_NE(msg.find("bad.pch:10: bad number '5.0000q0E-01' in columns 55-72"), std::string::npos) << msg;
}

TEST(FeNastranErrors, GridInAnotherCoordinateSystem) {
  const std::string msg =
      error_message([&] { parse_nastran_grids("GRID           7       2     0.5     0.0     0.0\n", "cs.bdf"); });
  EXPECT_NE(msg.find("cs.bdf:1: GRID 7 uses coordinate system CP = 2, CD = 0"), std::string::npos) << msg;
  const std::string twice = error_message([&] { parse_nastran_grids("GRID,1,,0.,0.,0.\nGRID,1,,1.,0.,0.\n", "d.bdf"); });
  EXPECT_NE(twice.find("d.bdf:2: GRID 1 is defined twice"), std::string::npos) << twice;
}

}  // namespace
}  // namespace beamsense
