// CalculiX .frd reader: layout of real ccx 2.20 output, the synthetic modal model, fixed-width
// values that touch, elements, datasets, and one test per malformed-file case.
#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "beamsense/fe/fe.hpp"
#include "beamsense/io/limits.hpp"
#include "error_message.hpp"
#include "fe_synthetic.hpp"

namespace beamsense {
namespace {

using testing::error_message;

// An excerpt of what CalculiX 2.20 (Debian calculix-ccx) wrote for a 6-element C3D8 cantilever
// (*FREQUENCY, *NODE FILE U, *EL FILE S,E), cut to 4 nodes and 1 element, node and value
// columns kept exactly as written: long format, 100C value field "94.61665927".
const std::string kCcx =
    "    1C\n"
    "    1UUSER                                                              \n"
    "    1UPGM               CalculiX                                        \n"
    "    1UVERSION           Version 2.20                             \n"
    "    2C                             4                                     1\n"
    " -1         1 0.00000E+00-2.50000E-02-2.50000E-02\n"
    " -1         2 0.00000E+00-2.50000E-02 2.50000E-02\n"
    " -1         3 1.66667E-01 2.50000E-02-2.50000E-02\n"
    " -1         4 1.66667E-01 2.50000E-02 2.50000E-02\n"
    " -3\n"
    "    3C                             1                                     1\n"
    " -1         1    9    0    1\n"
    " -2         1         2         4         3\n"
    " -3\n"
    "    1PSTEP                         1           1           1          \n"
    "    1PGM                1.000000E+00                                  \n"
    "    1PGK                3.534231E+05                                  \n"
    "    1PHID                         -1                                  \n"
    "    1PSUBC                         0                                  \n"
    "    1PMODE                         1                                  \n"
    "  100CL  101 94.61665927           4                     2    1MODAL      1\n"
    " -4  DISP        4    1\n"
    " -5  D1          1    2    1    0\n"
    " -5  D2          1    2    2    0\n"
    " -5  D3          1    2    3    0\n"
    " -5  ALL         1    2    0    0    1ALL\n"
    " -1         1 0.00000E+00 0.00000E+00 0.00000E+00\n"
    " -1         2 0.00000E+00 0.00000E+00 0.00000E+00\n"
    " -1         3-3.42509E-02 6.92072E-01-2.98356E-01\n"
    " -1         4-3.42509E-02-6.92072E-01-1.00000E+00\n"
    " -3\n"
    "    1PSTEP                         2           1           1          \n"
    "    1PMODE                         1                                  \n"
    "  100CL  101 94.61665927           4                     2    1MODAL      1\n"
    " -4  STRESS      6    1\n"
    " -5  SXX         1    4    1    1\n"
    " -5  SYY         1    4    2    2\n"
    " -5  SZZ         1    4    3    3\n"
    " -5  SXY         1    4    1    2\n"
    " -5  SYZ         1    4    2    3\n"
    " -5  SZX         1    4    3    1\n"
    " -1         1 1.00000E+06-2.00000E+05 3.00000E+04-4.00000E+03 5.00000E+02-6.00000E+01\n"
    " -1         2 1.00000E+00 2.00000E+00 3.00000E+00 4.00000E+00 5.00000E+00 6.00000E+00\n"
    " -1         3 1.00000E+00 2.00000E+00 3.00000E+00 4.00000E+00 5.00000E+00 6.00000E+00\n"
    " -1         4 1.00000E+00 2.00000E+00 3.00000E+00 4.00000E+00 5.00000E+00 6.00000E+00\n"
    " -3\n"
    "    1PSTEP                         3           1           1          \n"
    "    1PMODE                         1                                  \n"
    "  100CL  101 94.61665927           4                     2    1MODAL      1\n"
    " -4  ERROR       1    1\n"
    " -5  STR(%)      1    1    0    0\n"
    " -1         1 7.19769E+01\n"
    " -1         2 7.19769E+01\n"
    " -1         3 7.19769E+01\n"
    " -1         4 7.19769E+01\n"
    " -3\n"
    "    1PSTEP                         4           1           2          \n"
    "  100CL  104 1.000000000           4                     0    4           1\n"
    " -4  DISP        4    1\n"
    " -5  D1          1    2    1    0\n"
    " -5  D2          1    2    2    0\n"
    " -5  D3          1    2    3    0\n"
    " -5  ALL         1    2    0    0    1ALL\n"
    " -1         1 0.00000E+00 0.00000E+00 0.00000E+00\n"
    " -1         2 0.00000E+00 0.00000E+00 0.00000E+00\n"
    " -1         3 1.00000E-03 2.00000E-03-3.00000E-03\n"
    " -1         4 1.00000E-03 2.00000E-03-3.12345E-03\n"
    " -3\n"
    "    1PSTEP                         5           1           2          \n"
    "  100CL  104 1.000000000           4                     0    4           1\n"
    " -4  TOSTRAIN    6    1\n"
    " -5  EXX         1    4    1    1\n"
    " -5  EYY         1    4    2    2\n"
    " -5  EZZ         1    4    3    3\n"
    " -5  EXY         1    4    1    2\n"
    " -5  EYZ         1    4    2    3\n"
    " -5  EZX         1    4    3    1\n"
    " -1         1 1.00000E-04-2.00000E-05 3.00000E-06-4.00000E-07 5.00000E-08-6.00000E-09\n"
    " -1         2 0.00000E+00 0.00000E+00 0.00000E+00 0.00000E+00 0.00000E+00 0.00000E+00\n"
    " -1         3 0.00000E+00 0.00000E+00 0.00000E+00 0.00000E+00 0.00000E+00 0.00000E+00\n"
    " -1         4 0.00000E+00 0.00000E+00 0.00000E+00 0.00000E+00 0.00000E+00 0.00000E+00\n"
    " -3\n"
    " 9999\n";

/// kCcx with the first occurrence of `from` replaced by `to`.
std::string edited(const std::string& from, const std::string& to, std::string text = kCcx) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(FeFrd, ReadsCalculixLayout) {
  const FeModel m = parse_frd(kCcx, "ccx.frd");
  ASSERT_EQ(m.nodes.size(), 4u);
  EXPECT_EQ(m.nodes[2].id, 3);
  EXPECT_DOUBLE_EQ(m.nodes[2].x(0), 0.166667);
  EXPECT_DOUBLE_EQ(m.nodes[2].x(1), 0.025);
  EXPECT_DOUBLE_EQ(m.nodes[2].x(2), -0.025);
  ASSERT_EQ(m.elements.size(), 1u);
  EXPECT_EQ(m.elements[0].type, 9);
  EXPECT_EQ(m.elements[0].nodes, (std::vector<long long>{1, 2, 4, 3}));

  ASSERT_EQ(m.steps.size(), 2u);  // mode 1 (DISP, STRESS; ERROR skipped) and the static step
  const FeStep& mode = m.steps[0];
  EXPECT_EQ(mode.analysis, FeAnalysis::frequency);
  EXPECT_EQ(mode.mode, 1);
  EXPECT_DOUBLE_EQ(mode.frequency_hz, 94.61665927);
  EXPECT_DOUBLE_EQ(mode.generalized_mass, 1.0);
  EXPECT_DOUBLE_EQ(mode.generalized_stiffness, 3.534231e5);
  EXPECT_NEAR(mode.eigenvalue, 3.534231e5, 1e-6 * 3.534231e5);  // (2 pi f)^2
  ASSERT_EQ(mode.displacement.cols(), 3);
  // values that touch: "-3.42509E-02 6.92072E-01-2.98356E-01"
  EXPECT_DOUBLE_EQ(mode.displacement(2, 0), -3.42509e-2);
  EXPECT_DOUBLE_EQ(mode.displacement(2, 1), 6.92072e-1);
  EXPECT_DOUBLE_EQ(mode.displacement(2, 2), -2.98356e-1);
  EXPECT_DOUBLE_EQ(mode.displacement(3, 1), -6.92072e-1);
  ASSERT_EQ(mode.stress.cols(), 6);
  EXPECT_DOUBLE_EQ(mode.stress(0, 0), 1e6);
  EXPECT_DOUBLE_EQ(mode.stress(0, 5), -60.0);
  EXPECT_FALSE(mode.has_strain());

  const FeStep& st = m.steps[1];
  EXPECT_EQ(st.analysis, FeAnalysis::static_);
  EXPECT_EQ(st.number, 4);
  EXPECT_EQ(st.mode, 0);
  EXPECT_DOUBLE_EQ(st.value, 1.0);
  EXPECT_DOUBLE_EQ(st.displacement(3, 2), -3.12345e-3);
  ASSERT_EQ(st.strain.cols(), 6);
  EXPECT_DOUBLE_EQ(st.strain(0, 0), 1e-4);
  EXPECT_DOUBLE_EQ(st.strain(0, 4), 5e-8);
  EXPECT_EQ(m.last_static(), &m.steps[1]);
  EXPECT_EQ(m.modes().size(), 1u);

  // The unknown dataset ERROR is skipped, not fatal, and reported once.
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_NE(m.warnings[0].find("ccx.frd:50: dataset ERROR is not used"), std::string::npos) << m.warnings[0];
}

TEST(FeFrd, ShortFormatAndTwentyNodeElements) {
  std::string s = "    1C\n    2C                             3                                     0\n";
  s += " -1    1 0.00000E+00 0.00000E+00 0.00000E+00\n";
  s += " -1    2 1.00000E+00 0.00000E+00 0.00000E+00\n";
  s += " -199999-1.00000E+00-2.00000E+00-3.00000E+00\n";  // id and value touch
  s += " -3\n    3C                             1                                     0\n";
  s += " -1    7    4    0    1\n -2    1    2999991234512346    1    299999    1    2\n";
  s += " -2    2    1    2    1    2    1    2    1    2    1\n -3\n 9999\n";
  // 20 node ids of an he20 element over two -2 records (I5 fields that touch: 99999 12345 12346)
  const std::string nodes20 = s;
  const std::string msg = error_message([&] { parse_frd(nodes20, "short.frd"); });
  // node 12345 is not defined: the element check names it
  EXPECT_NE(msg.find("element 7 refers to node 12345"), std::string::npos) << msg;

  std::string ok = "    1C\n    2C                             3                                     0\n";
  ok += " -1    1 0.00000E+00 0.00000E+00 0.00000E+00\n -1    2 1.00000E+00 0.00000E+00 0.00000E+00\n";
  ok += " -199999-1.00000E+00-2.00000E+00-3.00000E+00\n -3\n";
  ok += "    3C                             1                                     0\n -1    7   11    0    1\n";
  ok += " -2    199999\n -3\n 9999\n";
  const FeModel m = parse_frd(ok, "short.frd");
  ASSERT_EQ(m.nodes.size(), 3u);
  EXPECT_EQ(m.nodes[2].id, 99999);
  EXPECT_DOUBLE_EQ(m.nodes[2].x(0), -1.0);
  EXPECT_DOUBLE_EQ(m.nodes[2].x(2), -3.0);
  ASSERT_EQ(m.elements.size(), 1u);
  EXPECT_EQ(m.elements[0].nodes, (std::vector<long long>{1, 99999}));
}

TEST(FeFrd, ContinuationRecordsAndThreeDigitExponents) {
  // 7 components: 6 on the -1 record, 1 on a -2 continuation; Fortran drops the E of a
  // three-digit exponent.
  std::string s = "    1C\n    2C                             1                                     1\n";
  s += " -1         1 0.00000E+00 0.00000E+00 0.00000E+00\n -3\n";
  s += "  100CL  101 1.00000E+00           1                     0    1           1\n";
  s += " -4  WIDE        7    1\n";
  for (int c = 1; c <= 7; ++c) s += fmt::format(" -5  C{}          1    1    0    0\n", c);
  s += " -1         1 1.00000E+00 2.00000E+00 3.00000E+00 4.00000E+00 5.00000E+00 6.00000E+00\n";
  s += " -2           1.23456-100\n -3\n 9999\n";
  const FeModel m = parse_frd(s, "wide.frd");
  EXPECT_EQ(m.steps.size(), 1u);
  EXPECT_EQ(m.warnings.size(), 1u);  // WIDE is not a beamsense dataset
  double v = 0;
  ASSERT_TRUE(fe_detail::parse_real("1.23456-100", v));
  EXPECT_DOUBLE_EQ(v, 1.23456e-100);
  ASSERT_TRUE(fe_detail::parse_real("2.5900-3", v));
  EXPECT_DOUBLE_EQ(v, 2.59e-3);
  ASSERT_TRUE(fe_detail::parse_real("-1.D+3", v));
  EXPECT_DOUBLE_EQ(v, -1000.0);
  EXPECT_FALSE(fe_detail::parse_real("1.2.3", v));
  EXPECT_FALSE(fe_detail::parse_real("************", v));
}

TEST(FeFrd, SyntheticModalModelRoundTrips) {
  testing::SynthModel sm;
  sm.length = 1.0;
  sm.nodes = testing::beam_nodes(testing::uniform(1.0, 11), 0.08, 0.02);
  sm.modes = {{12.5, testing::bending(1.0, 0, true)}, {61.25, testing::bending(1.0, 0, false)},
              {400.0, testing::torsion(1.0, 0)}};
  const auto path = testing::write_temp("synthetic.frd", testing::frd_text(sm));
  const FeModel m = read_frd(path);
  EXPECT_EQ(m.source, path.string());
  ASSERT_EQ(m.nodes.size(), sm.nodes.size());
  ASSERT_EQ(m.modes().size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const FeStep& s = *m.modes()[i];
    EXPECT_EQ(s.mode, static_cast<int>(i + 1));
    EXPECT_NEAR(s.frequency_hz, sm.modes[i].frequency_hz, 1e-5 * sm.modes[i].frequency_hz);
    const Eigen::Matrix3Xd d = sm.displacement(i);
    EXPECT_LE((s.displacement.transpose() - d).cwiseAbs().maxCoeff(), 1e-5 * d.cwiseAbs().maxCoeff() + 1e-12);
  }
}

// ---- one test per malformed-file case ----------------------------------------------------

long peak_rss_kb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

// Pins: a results file of 1 GiB + 1 byte was read up to the limit before it was refused
// (12.6 s and 1 GiB of memory through `modes extract`); it is now refused before a byte is
// read. A (sparse) file of exactly the limit is read whole and fails as malformed at line 1.
TEST(FeFrdErrors, FileSizeLimitJustOverAndJustUnder) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("beamsense_frd_limit_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::uintmax_t max = limits::max_fe_file_bytes;
  const fs::path over = dir / "over.frd", at = dir / "at.frd";
  { std::ofstream{over}; }
  { std::ofstream{at}; }
  fs::resize_file(over, max + 1);
  fs::resize_file(at, max);
  const long peak_before = peak_rss_kb();
  EXPECT_EQ(testing::error_message([&] { (void)read_frd(over); }),
            over.string() + ": the file is larger than 1073741824 bytes (the limit for a FE results file read whole, "
                            "docs/file-formats.md \"Limits\"); expected a smaller FE results file");
  EXPECT_LT(peak_rss_kb() - peak_before, 64 * 1024) << "kB: the file was read before the refusal";
  const std::string m = testing::error_message([&] { (void)read_frd(at); });
  EXPECT_EQ(m.rfind(at.string() + ":1: unknown record", 0), 0u) << m.substr(0, 200);
  fs::remove_all(dir);
}

TEST(FeFrdErrors, TruncatedNodeBlock) {
  const std::string text = kCcx.substr(0, kCcx.find(" -1         3 1.66667E-01"));
  const std::string msg = error_message([&] { parse_frd(text, "t.frd"); });
  EXPECT_NE(msg.find("t.frd:7: the node block (2C at line 5) ends without its -3 record (truncated?)"), std::string::npos)
      << msg;
}

TEST(FeFrdErrors, BadNumber) {
  const std::string msg = error_message(
      [&] { parse_frd(edited("-3.42509E-02 6.92072E-01", "-3.42509E-02 6.92x72E-01"), "b.frd"); });
  EXPECT_NE(msg.find("b.frd:29: bad number '6.92x72E-01' for a result value; expected a number in a 12-column E12.5 "
                     "field"),
            std::string::npos)
      << msg;
}

TEST(FeFrdErrors, MissingEndRecord) {
  const std::string text = kCcx.substr(0, kCcx.rfind(" 9999"));
  const std::string msg = error_message([&] { parse_frd(text, "e.frd"); });
  EXPECT_NE(msg.find("e.frd:82: the file ends without the 9999 end record (truncated?)"), std::string::npos) << msg;
}

TEST(FeFrdErrors, TruncatedResultsBlock) {
  const std::string text = kCcx.substr(0, kCcx.find(" -1         4-3.42509E-02"));
  const std::string msg = error_message([&] { parse_frd(text, "r.frd"); });
  EXPECT_NE(msg.find("(100C at line 21, dataset DISP) ends without its -3 record"), std::string::npos) << msg;
}

// Pins: a mode whose displacements are all zero (a blanked file) was read, then dropped by the
// classification: fewer modes with exit 0. It is an error at the results block.
TEST(FeFrdErrors, ModeWithZeroDisplacements) {
  const std::string zeros =
      " -1         3 0.00000E+00 0.00000E+00 0.00000E+00\n -1         4 0.00000E+00 0.00000E+00 0.00000E+00\n";
  const std::string text =
      edited(" -1         3-3.42509E-02 6.92072E-01-2.98356E-01\n -1         4-3.42509E-02-6.92072E-01-1.00000E+00\n",
             zeros);
  const std::string msg = error_message([&] { parse_frd(text, "z.frd"); });
  EXPECT_NE(msg.find("z.frd:21: mode 1: every displacement of dataset DISP is zero; expected a mode shape with "
                     "non-zero displacements"),
            std::string::npos)
      << msg;
  // A static step with zero displacements (no load) stays readable.
  const std::string statics =
      edited(" -1         3 1.00000E-03 2.00000E-03-3.00000E-03\n -1         4 1.00000E-03 2.00000E-03-3.12345E-03\n",
             zeros);
  EXPECT_NO_THROW(parse_frd(statics, "s.frd"));
}

TEST(FeFrdErrors, NodeCountMismatch) {
  const std::string msg = error_message(
      [&] { parse_frd(edited("    2C                             4", "    2C                             5"), "n.frd"); });
  EXPECT_NE(msg.find("n.frd:5: the node block declares 5 nodes but has 4"), std::string::npos) << msg;
}

TEST(FeFrdErrors, ResultsBlockCountMismatch) {
  const std::string msg = error_message([&] {
    parse_frd(edited("  100CL  101 94.61665927           4", "  100CL  101 94.61665927           3"), "c.frd");
  });
  EXPECT_NE(msg.find("c.frd:21: the results block of dataset DISP declares 3 nodes but has 4"), std::string::npos)
      << msg;
}

TEST(FeFrdErrors, ResultForUnknownNode) {
  const std::string msg =
      error_message([&] { parse_frd(edited(" -1         4-3.42509E-02", " -1        44-3.42509E-02"), "u.frd"); });
  EXPECT_NE(msg.find("u.frd:30: dataset DISP gives a value for node 44, which the node block does not define"),
            std::string::npos)
      << msg;
}

TEST(FeFrdErrors, TooFewValuesInARecord) {
  const std::string msg = error_message(
      [&] { parse_frd(edited("-3.42509E-02-6.92072E-01-1.00000E+00", "-3.42509E-02-6.92072E-01"), "v.frd"); });
  EXPECT_NE(msg.find("v.frd:30: node 4 of dataset DISP has 2 values; expected 3 values"), std::string::npos) << msg;
}

TEST(FeFrdErrors, ElementWithWrongNodeCount) {
  const std::string msg =
      error_message([&] { parse_frd(edited(" -2         1         2         4         3", " -2         1         2"), "el.frd"); });
  EXPECT_NE(msg.find("el.frd:12: element 1 (type 9) has 2 nodes; expected 4 node numbers for element type 9"),
            std::string::npos)
      << msg;
}

TEST(FeFrdErrors, FrequencyDisagreesWithGeneralizedStiffness) {
  const std::string msg = error_message(
      [&] { parse_frd(edited("    1PGK                3.534231E+05", "    1PGK                4.534231E+05"), "k.frd"); });
  EXPECT_NE(msg.find("k.frd:21: mode 1: frequency 94.61665927 Hz in the 100C header but sqrt(1PGK/1PGM)/2pi"),
            std::string::npos)
      << msg;
}

TEST(FeFrdErrors, BinaryBlockIsRefused) {
  const std::string msg = error_message([&] {
    parse_frd(edited("    2C                             4                                     1",
                     "    2C                             4                                     2"),
              "bin.frd");
  });
  EXPECT_NE(msg.find("bin.frd:5: binary frd block (format indicator 2/3); expected an ASCII frd file"), std::string::npos)
      << msg;
}

TEST(FeFrdErrors, UnknownRecord) {
  const std::string msg = error_message([&] { parse_frd(edited("    3C", "    7X"), "x.frd"); });
  EXPECT_NE(msg.find("x.frd:11: unknown record '7X"), std::string::npos) << msg;
}

TEST(FeFrdErrors, MissingFile) {
  const std::string msg = error_message([&] { read_frd("/nonexistent/model.frd"); });
  EXPECT_NE(msg.find("/nonexistent/model.frd: cannot open (No such file or directory); expected a readable FE results file"), std::string::npos) << msg;
  const std::string ext = error_message([&] { read_fe("model.odb"); });
  EXPECT_NE(ext.find("unknown FE results extension '.odb'"), std::string::npos) << ext;
}

}  // namespace
}  // namespace beamsense
