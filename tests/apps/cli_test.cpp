// Integration tests of the `beamsense` command-line tool: each runs the built executable
// (BEAMSENSE_CLI) in a fresh temporary directory and checks its files, stdout, stderr and
// exit status. Numbers are checked with the library's CSV readers, independently of `compare`.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <gtest/gtest.h>

#include "beamsense/core/geometry.hpp"
#include "beamsense/io/config.hpp"
#include "beamsense/io/csv.hpp"
#include "beamsense/io/limits.hpp"
#include "beamsense/rotor/rotating_beam.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define BEAMSENSE_CLI_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BEAMSENSE_CLI_TEST_ASAN 1
#endif
#endif

namespace {

namespace fs = std::filesystem;
using Table = std::vector<std::vector<std::string>>;

const std::string kExample = BEAMSENSE_SOURCE_DIR "/examples/circular-beam.yaml";
// The same beam and sensors, read as raw channels (bridges, strain legs, wavelengths).
const std::string kRawExample = BEAMSENSE_SOURCE_DIR "/examples/circular-beam-raw.yaml";
// Small load case 1 of the thesis (chapter 5).
const std::string kLoadCase1 = "--load Fz=-15000,Fy=-10000,Mt=0";

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(text);
  while (std::getline(in, field, sep)) out.push_back(field);
  return out;
}

Table read_table(const fs::path& path) {
  Table table;
  for (const std::string& line : split(read_text(path), '\n')) table.push_back(split(line, ','));
  return table;
}

void write_table(const fs::path& path, const Table& table) {
  std::string text;
  for (const auto& row : table) {
    for (std::size_t i = 0; i < row.size(); ++i) text += (i ? "," : "") + row[i];
    text += '\n';
  }
  write_text(path, text);
}

std::size_t column(const Table& table, const std::string& name) {
  const auto& header = table.at(0);
  const auto it = std::find(header.begin(), header.end(), name);
  EXPECT_NE(it, header.end()) << "no column " << name;
  return static_cast<std::size_t>(it - header.begin());
}

std::vector<double> xis(const beamsense::ShapeCsv& csv) {
  std::vector<double> out;
  for (const auto& r : csv.rows) out.push_back(r.xi);
  return out;
}

/// The whitespace-separated words of the first line of `text` whose first word is `first`.
std::vector<std::string> line_starting(const std::string& text, const std::string& first) {
  for (const std::string& line : split(text, '\n')) {
    std::istringstream in(line);
    std::vector<std::string> words;
    for (std::string w; in >> w;) words.push_back(w);
    if (!words.empty() && words[0] == first) return words;
  }
  return {};
}

/// The word after `word` in `words` (empty when there is none).
std::string word_after(const std::vector<std::string>& words, const std::string& word) {
  const auto it = std::find(words.begin(), words.end(), word);
  return it == words.end() || it + 1 == words.end() ? std::string() : *(it + 1);
}

/// The cells err % and pt % of `compare`'s table as printed: 4 decimals, "-" when empty.
std::string cell(std::optional<double> percent) { return percent ? fmt::format("{:.4f}", *percent) : "-"; }

struct Result {
  int status = -1;
  std::string out, err;
};

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / fmt::format("beamsense_cli_{}_{}", info->name(), ::getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    io_ = dir_.string() + ".io";
    fs::create_directories(io_);
  }
  void TearDown() override {
    if (HasFailure()) {
      std::fprintf(stderr, "files kept in %s\n", dir_.c_str());
      return;
    }
    fs::remove_all(dir_);
    fs::remove_all(io_);
  }

  fs::path path(const std::string& name) const { return dir_ / name; }

  /// Runs `beamsense <args>` in the test's directory.
  Result run(const std::string& args, const std::string& prefix = "") const {
    const fs::path out = io_ / "stdout", err = io_ / "stderr";
    const std::string command = fmt::format("cd '{}' && {}'{}' {} >'{}' 2>'{}'", dir_.string(), prefix,
                                            BEAMSENSE_CLI, args, out.string(), err.string());
    const int raw = std::system(command.c_str());
    Result r;
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.out = read_text(out);
    r.err = read_text(err);
    return r;
  }

  /// Runs and expects `status`, printing the output otherwise.
  Result run_expect(const std::string& args, int status) const {
    Result r = run(args);
    EXPECT_EQ(r.status, status) << "beamsense " << args << "\nstdout:\n" << r.out << "stderr:\n" << r.err;
    return r;
  }

  void simulate(const std::string& args) const {
    run_expect(fmt::format("simulate --config '{}' {}", kExample, args), 0);
  }
  Result reconstruct(const std::string& args, int status = 0) const {
    return run_expect(fmt::format("reconstruct --config '{}' {}", kExample, args), status);
  }

  std::vector<std::string> temporaries() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_))
      if (e.path().filename().string().find(".tmp") != std::string::npos) out.push_back(e.path().string());
    return out;
  }

  fs::path dir_, io_;
};

TEST_F(Cli, SmallLoadCase1IsWithinThesisAccuracyAtEveryStation) {
  simulate(kLoadCase1 + " --strains S.csv --truth T.csv");
  const Result r = reconstruct("--strains S.csv --out O.csv");
  EXPECT_NE(r.err.find("reconstructed 1 frame, 0 flagged"), std::string::npos) << r.err;

  const beamsense::Config config = beamsense::load_config(kExample);
  const auto truth = beamsense::read_shape_csv(path("T.csv"));
  const auto shape = beamsense::read_shape_csv(path("O.csv"));
  const std::size_t stations = config.layout.stations.size();
  ASSERT_EQ(shape.rows.size(), stations + config.options.output_points.size());
  ASSERT_EQ(xis(shape), xis(truth));
  double largest = 0.0;
  for (std::size_t i = 0; i < stations; ++i) {
    const auto& s = shape.rows[i];
    const auto& t = truth.rows[i];
    ASSERT_EQ(s.xi, config.layout.stations[i].xi);
    ASSERT_LT(t.v, 0.0);  // Fy < 0 bends toward -Y, Fz < 0 toward -Z
    ASSERT_LT(t.w, 0.0);
    EXPECT_EQ(t.phi, 0.0);
    // No torque: the twist is what the transverse-shear pass leaves of the shear forces' shear
    // strain (the shear force from a 3-mode fit of the curvatures; 5.5e-5 rad at 0.54 m).
    EXPECT_LE(std::abs(s.phi), 1e-4);
    const double ev = std::abs(s.v - t.v) / std::abs(t.v) * 100.0;
    const double ew = std::abs(s.w - t.w) / std::abs(t.w) * 100.0;
    EXPECT_LE(ev, 0.02) << "v at xi = " << s.xi;
    EXPECT_LE(ew, 0.02) << "w at xi = " << s.xi;
    largest = std::max({largest, ev, ew});
  }
  EXPECT_GT(largest, 0.001);  // the thesis's 0.017 % at the station nearest the tip: a real comparison
}

TEST_F(Cli, MainJobLargeLoadCase2BendingWithinThesisFigure) {
  simulate("--load Fz=150000,Fy=150000,Mt=-10000 --strains S.csv --truth T.csv");
  reconstruct("--strains S.csv --out O.csv");
  const Result r = run_expect(fmt::format("compare --shape O.csv --truth T.csv --config '{}'", kExample), 0);

  // The expected numbers, from the CSVs: the span maxima over every point, the tip (beyond
  // the last station) included; the summary over the stations only.
  const beamsense::Config config = beamsense::load_config(kExample);
  const auto truth = beamsense::read_shape_csv(path("T.csv"));
  const auto shape = beamsense::read_shape_csv(path("O.csv"));
  ASSERT_EQ(xis(shape), xis(truth));
  double max_v = 0.0, max_w = 0.0;
  for (const auto& t : truth.rows) {
    max_v = std::max(max_v, std::abs(t.v));
    max_w = std::max(max_w, std::abs(t.w));
  }
  // The tip, beyond the last station, sets the scale: a maximum over the stations would not do.
  ASSERT_GT(max_v, std::abs(truth.rows.at(config.layout.stations.size() - 1).v));
  double pointwise = 0.0, span_relative = 0.0;
  for (std::size_t i = 0; i < config.layout.stations.size(); ++i) {
    const auto& s = shape.rows[i];
    const auto& t = truth.rows[i];
    const double pv = std::abs(s.v - t.v) / std::abs(t.v) * 100.0, pw = std::abs(s.w - t.w) / std::abs(t.w) * 100.0;
    const double ev = std::abs(s.v - t.v) / max_v * 100.0, ew = std::abs(s.w - t.w) / max_w * 100.0;
    pointwise = std::max({pointwise, pv, pw});
    span_relative = std::max({span_relative, ev, ew});
    // xi, v, v_ref, err %, pt %, w, w_ref, err %, pt %, phi, phi_ref, err %, pt %
    const auto row = line_starting(r.out, fmt::format("{:.4g}", s.xi));
    ASSERT_EQ(row.size(), 13u) << r.out;
    EXPECT_NEAR(std::stod(row[3]), ev, 5.1e-5) << "v at xi = " << s.xi;
    EXPECT_NEAR(std::stod(row[4]), pv, 5.1e-5) << "v at xi = " << s.xi;
    EXPECT_NEAR(std::stod(row[7]), ew, 5.1e-5) << "w at xi = " << s.xi;
    EXPECT_NEAR(std::stod(row[8]), pw, 5.1e-5) << "w at xi = " << s.xi;
  }
  // The thesis's figure is point-wise: within 2.5 % at the stations, and above 1 % because
  // the rotation by phi is missing from linear strains (CONVENTIONS.md).
  EXPECT_GT(pointwise, 1.0);
  EXPECT_LT(pointwise, 2.5);

  // "largest err % (relative to the span maximum) at the 5 stations: bending X % (w at ...), twist Y % (...)"
  const auto words = line_starting(r.out, "largest");
  EXPECT_NE(r.out.find("relative to the span maximum) at the 5 stations: bending "), std::string::npos) << r.out;
  const std::string bending = word_after(words, "bending");
  ASSERT_FALSE(bending.empty()) << r.out;
  EXPECT_NEAR(std::stod(bending), span_relative, 5.1e-5) << r.out;
  EXPECT_LT(span_relative, pointwise);  // the stations' deflections are below the tip's
}

TEST_F(Cli, CompareTabulatesRelativeErrorsOfOneFrame) {
  write_text(path("truth.csv"),
             "time,xi,v,w,phi\n"
             "0,0.5,0.002,-0.004,0\n"
             "0,1,0.01,-0.02,0.05\n"
             "1,0.5,0.004,-0.008,0.01\n"
             "1,1,0.02,-0.04,0.1\n");
  write_text(path("shape.csv"),
             "time,xi,v,w,phi\n"
             "0,0.5,0.00202,-0.00398,0.001\n"
             "0,1,0.0099,-0.0203,0.049\n"
             "1,0.5,0.0044,-0.008,0.01\n"
             "1,1,0.02,-0.04,0.1\n");
  // Frame 0, span maxima |v_ref| 0.01, |w_ref| 0.02, |phi_ref| 0.05: at 0.5, v is 0.00002 off
  // (0.2 % of 0.01, 1 % of 0.002), w 0.00002 (0.1 %, 0.5 %), phi 0.001 (2 %, and no
  // point-wise error against a zero reference).
  const Result first = run_expect("compare --shape shape.csv --truth truth.csv", 0);
  EXPECT_NE(first.out.find("err % = |x - x_ref| / max over the span of |x_ref| (over the 2 compared points: "
                           "v 0.01 m, w 0.02 m, phi 0.05 rad)"),
            std::string::npos)
      << first.out;
  EXPECT_EQ(line_starting(first.out, "0.5"),
            (std::vector<std::string>{"0.5", "0.00202", "0.002", "0.2000", "1.0000", "-0.00398", "-0.004", "0.1000",
                                      "0.5000", "0.001", "0", "2.0000", "-"}))
      << first.out;
  EXPECT_EQ(line_starting(first.out, "1"),
            (std::vector<std::string>{"1", "0.0099", "0.01", "1.0000", "1.0000", "-0.0203", "-0.02", "1.5000",
                                      "1.5000", "0.049", "0.05", "2.0000", "2.0000"}))
      << first.out;
  EXPECT_EQ(first.out.find("10.0000"), std::string::npos) << "only the first frame: " << first.out;
  // phi is 0.001 off at both points: which one the summary names is a matter of rounding.
  EXPECT_NE(first.out.find("largest err % (relative to the span maximum) over the 2 compared points: "
                           "bending 1.5000 % (w at xi = 1 m), twist 2.0000 % (phi at xi = "),
            std::string::npos)
      << first.out;

  // Frame 1: v at 0.5 is 0.0004 off, 2 % of the span's 0.02 and 10 % of its own 0.004.
  const Result second = run_expect("compare --shape shape.csv --truth truth.csv --time 1", 0);
  EXPECT_NE(second.out.find("frame at time 1 s"), std::string::npos) << second.out;
  EXPECT_EQ(line_starting(second.out, "0.5").at(3), "2.0000") << second.out;
  EXPECT_EQ(line_starting(second.out, "0.5").at(4), "10.0000") << second.out;
  EXPECT_NE(second.out.find("bending 2.0000 % (v at xi = 0.5 m), twist 0.0000 %"), std::string::npos)
      << second.out;

  const Result missing = run_expect("compare --shape shape.csv --truth truth.csv --time 7", 2);
  EXPECT_NE(missing.err.find("no frame at time 7"), std::string::npos) << missing.err;
}

TEST_F(Cli, CompareMeasuresNearZeroReferencesAgainstTheSpanMaximum) {
  // Frame 0: phi_ref and v_ref are 1e-18 at the root (a clamped root as a solver writes it),
  // w is zero along the whole span; at 0.1, v_ref is 2e-3 of its span maximum (point-wise
  // error shown) and phi_ref 0.5e-3 of its own (negligible). Frame 1: phi is zero everywhere.
  struct Point {
    double time, xi, v, w, phi;
  };
  const std::vector<Point> truth = {{0, 0, 1e-18, 0, 1e-18},   {0, 0.1, 2e-5, 0, 2.5e-5}, {0, 0.5, 0.004, 0, 0.02},
                                    {0, 1, 0.01, 0, 0.05},      {1, 0, 1e-18, 0, 0},       {1, 1, 0.01, 0, 0}};
  const std::vector<Point> shape = {{0, 0, 2e-6, 1e-6, 3e-6},   {0, 0.1, 2.1e-5, 0, 2.6e-5},
                                    {0, 0.5, 0.0041, 0, 0.0196}, {0, 1, 0.00985, 0, 0.0505},
                                    {1, 0, 2e-6, 0, 1e-6},       {1, 1, 0.0101, 0, 0.001}};
  const auto write = [&](const std::string& name, const std::vector<Point>& points) {
    std::string text = "time,xi,v,w,phi\n";
    for (const Point& p : points) text += fmt::format("{},{},{},{},{}\n", p.time, p.xi, p.v, p.w, p.phi);
    write_text(path(name), text);
  };
  write("truth.csv", truth);
  write("shape.csv", shape);

  // The expected cells, from the numbers above: the span maxima of frame 0 are v 0.01, w 0,
  // phi 0.05; point-wise where |x_ref| >= 1e-3 x the maximum.
  const auto span_cell = [](double x, double ref, double max) {
    if (max == 0.0) return cell(std::nullopt);
    return cell(std::abs(x - ref) / max * 100.0);
  };
  const auto point_cell = [](double x, double ref, double max) {
    if (max == 0.0 || std::abs(ref) < 1e-3 * max) return cell(std::nullopt);
    return cell(std::abs(x - ref) / std::abs(ref) * 100.0);
  };
  const auto expect_rows = [&](const Result& r, double time, double max_v, double max_w, double max_phi) {
    for (std::size_t i = 0; i < truth.size(); ++i) {
      if (truth[i].time != time) continue;
      const Point &s = shape[i], &t = truth[i];
      const auto row = line_starting(r.out, fmt::format("{:.4g}", t.xi));
      ASSERT_EQ(row.size(), 13u) << r.out;
      EXPECT_EQ((std::vector<std::string>{row[3], row[4], row[7], row[8], row[11], row[12]}),
                (std::vector<std::string>{span_cell(s.v, t.v, max_v), point_cell(s.v, t.v, max_v),
                                          span_cell(s.w, t.w, max_w), point_cell(s.w, t.w, max_w),
                                          span_cell(s.phi, t.phi, max_phi), point_cell(s.phi, t.phi, max_phi)}))
          << "time " << time << ", xi = " << t.xi << "\n"
          << r.out;
    }
  };

  const Result first = run_expect("compare --shape shape.csv --truth truth.csv", 0);
  expect_rows(first, 0, 0.01, 0.0, 0.05);
  // By hand: at the root v is 2e-6 off, 0.02 % of 0.01 (and 2e14 % of its own 1e-18), phi
  // 3e-6, 0.006 % of 0.05; at 0.1, v 1e-6 off, 5 % of its own 2e-5.
  EXPECT_EQ(line_starting(first.out, "0"),
            (std::vector<std::string>{"0", "2e-06", "1e-18", "0.0200", "-", "1e-06", "0", "-", "-", "3e-06", "1e-18",
                                      "0.0060", "-"}))
      << first.out;
  EXPECT_EQ(line_starting(first.out, "0.1").at(4), "5.0000") << first.out;
  EXPECT_EQ(line_starting(first.out, "0.1").at(12), "-") << first.out;
  // v at the tip: 0.00015 off, 1.5 % of 0.01; phi at the tip: 0.0005 off, 1 % of 0.05.
  EXPECT_NE(first.out.find("over the 4 compared points: bending 1.5000 % (v at xi = 1 m; w_ref is zero), "
                           "twist 1.0000 % (phi at xi = 1 m)"),
            std::string::npos)
      << first.out;

  const Result second = run_expect("compare --shape shape.csv --truth truth.csv --time 1", 0);
  expect_rows(second, 1, 0.01, 0.0, 0.0);
  EXPECT_NE(second.out.find("v 0.01 m, w 0 m, phi 0 rad"), std::string::npos) << second.out;
  EXPECT_NE(second.out.find("bending 1.0000 % (v at xi = 1 m; w_ref is zero), twist - (reference is zero)"),
            std::string::npos)
      << second.out;
}

TEST_F(Cli, CompareSummaryShowsAFailedPoint) {
  // A failed point (nan) wins the summary over larger numbers, also where the reference is
  // zero (the root) and where it is zero along the whole span (phi); a point missing from
  // the truth is skipped with a warning.
  write_text(path("truth.csv"),
             "time,xi,v,w,phi\n"
             "0,0,0,0,0\n"
             "0,1,0.01,-0.02,0\n");
  write_text(path("shape.csv"),
             "time,xi,v,w,phi\n"
             "0,0,nan,nan,nan\n"
             "0,0.5,0.001,0.001,0.001\n"
             "0,1,0.02,-0.01,0.1\n");
  const Result r = run_expect("compare --shape shape.csv --truth truth.csv", 0);
  EXPECT_NE(r.err.find("truth.csv: no row at time 0 s, xi = 0.5 m; point skipped"), std::string::npos) << r.err;
  EXPECT_EQ(line_starting(r.out, "0.5"), std::vector<std::string>{}) << r.out;
  EXPECT_EQ(line_starting(r.out, "0"),
            (std::vector<std::string>{"0", "nan", "0", "nan", "-", "nan", "0", "nan", "-", "nan", "0", "nan", "-"}))
      << r.out;
  EXPECT_EQ(line_starting(r.out, "1").at(3), "100.0000") << r.out;
  EXPECT_EQ(line_starting(r.out, "1").at(11), "-") << r.out;
  EXPECT_NE(r.out.find("over the 2 compared points: bending nan % (v at xi = 0 m), "
                       "twist nan % (phi at xi = 0 m; phi_ref is zero)"),
            std::string::npos)
      << r.out;
}

TEST_F(Cli, MissingChannelFailsAndLeavesTheOutputUntouched) {
  simulate(kLoadCase1 + " --strains S.csv");
  Table table = read_table(path("S.csv"));
  const std::size_t dropped = column(table, "s3_sg2_shear");
  for (auto& row : table) row.erase(row.begin() + static_cast<std::ptrdiff_t>(dropped));
  write_table(path("S.csv"), table);
  const std::string precious = "precious,old\r\nresult\n";
  write_text(path("O.csv"), precious);

  const Result r = reconstruct("--strains S.csv --out O.csv", 2);
  EXPECT_EQ(r.err.rfind("beamsense: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("s3_sg2_shear"), std::string::npos) << r.err;
  EXPECT_EQ(read_text(path("O.csv")), precious);
  EXPECT_EQ(temporaries(), std::vector<std::string>{});
}

TEST_F(Cli, MalformedRowAfterGoodFramesLeavesTheOutputUntouched) {
  simulate(kLoadCase1 + " --frames 3 --strains S.csv");
  Table table = read_table(path("S.csv"));
  table[3][column(table, "s1_fo1_axial")] = "0.001x";  // file row 4, after two good frames
  write_table(path("S.csv"), table);
  write_text(path("O.csv"), "old\n");

  const Result r = reconstruct("--strains S.csv --out O.csv", 2);
  EXPECT_NE(r.err.find("S.csv:4"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("0.001x"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("reconstructed"), std::string::npos) << r.err;
  EXPECT_EQ(read_text(path("O.csv")), "old\n");
  EXPECT_EQ(temporaries(), std::vector<std::string>{});
}

TEST_F(Cli, ExtraColumnWarnsAndIsIgnored) {
  simulate(kLoadCase1 + " --strains S.csv");
  reconstruct("--strains S.csv --out plain.csv");
  Table table = read_table(path("S.csv"));
  table[0].insert(table[0].begin() + 2, "temperature");
  table[1].insert(table[1].begin() + 2, "21.5");
  write_table(path("S.csv"), table);

  const Result r = reconstruct("--strains S.csv --out O.csv");
  EXPECT_NE(r.err.find("beamsense: warning: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("temperature"), std::string::npos) << r.err;
  EXPECT_EQ(read_text(path("O.csv")), read_text(path("plain.csv")));
}

TEST_F(Cli, NanReadingFlagsOnlyItsFrame) {
  simulate(kLoadCase1 + " --frames 4 --strains S.csv");
  Table table = read_table(path("S.csv"));
  ASSERT_EQ(table.size(), 5u);
  table[2][column(table, "s2_fo1_axial")] = "nan";  // file row 3: the frame at time 1, one channel
  table[3][column(table, "s1_sg1_axial")] = "nan";  // file row 4: two channels of different stations
  table[3][column(table, "s4_fo1_axial")] = "inf";
  write_table(path("S.csv"), table);

  // Issue 10: one failed reading is left out (its precomputed plan), two at different
  // stations have none: that frame is NaN. Both are flagged and named.
  const Result r = reconstruct("--strains S.csv --out O.csv", 3);
  EXPECT_NE(r.err.find("S.csv:3: frame at time 1 flagged: channel s2_fo1_axial is nan (left out); solved without it"),
            std::string::npos) << r.err;
  EXPECT_NE(r.err.find("S.csv:4:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("written as NaN"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("reconstructed 4 frames, 2 flagged"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("S.csv:2:"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("S.csv:5:"), std::string::npos) << r.err;

  const auto shape = beamsense::read_shape_csv(path("O.csv"));
  ASSERT_EQ(shape.rows.size(), 24u);  // 4 frames x (5 stations + the tip)
  for (std::size_t i = 0; i < 6; ++i) {
    const auto &a = shape.rows[i], &without = shape.rows[6 + i], &lost = shape.rows[12 + i], &c = shape.rows[18 + i];
    EXPECT_EQ(a.time, 0.0);
    EXPECT_EQ(without.time, 1.0);
    EXPECT_EQ(c.time, 3.0);
    EXPECT_TRUE(std::isfinite(without.v) && std::isfinite(without.w) && without.w < 0.0);
    EXPECT_TRUE(std::isnan(lost.v) && std::isnan(lost.w) && std::isnan(lost.phi));
    EXPECT_TRUE(std::isfinite(a.v) && std::isfinite(a.w) && a.w < 0.0);
    EXPECT_EQ(a.v, c.v);  // same noise-free strains, same answer
    EXPECT_EQ(a.w, c.w);
  }
}

/// The largest |a - b| of v, w and phi over two shape files, relative to the largest |b|.
double relative_difference(const beamsense::ShapeCsv& a, const beamsense::ShapeCsv& b) {
  EXPECT_EQ(a.rows.size(), b.rows.size());
  double diff = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < std::min(a.rows.size(), b.rows.size()); ++i) {
    const auto &x = a.rows[i], &y = b.rows[i];
    EXPECT_EQ(x.time, y.time);
    EXPECT_EQ(x.xi, y.xi);
    for (const auto& [p, q] : {std::pair{x.v, y.v}, std::pair{x.w, y.w}, std::pair{x.phi, y.phi}}) {
      diff = std::max(diff, std::abs(p - q));
      scale = std::max(scale, std::abs(q));
    }
  }
  return diff / scale;
}

TEST_F(Cli, RawChannelsThroughTheTareGiveTheShapeOfTheStrainPath) {
  // One simulation writes the strains and the raw channels: quarter-bridge legs in mV/V,
  // strain legs, wavelengths with a 2 K/s temperature ramp, random zero offsets on every raw
  // channel, 5 unloaded frames first. Raw through --tare first:5 must give the strains' shape.
  run_expect(fmt::format("simulate --config '{}' --load Fz=-8000,Fy=-5000,Mt=800 --history sin:period=2,duration=2 "
                         "--dt 0.05 --noise 0.01 --tare-frames 5 --raw-offsets --temperature-ramp 2 --strains S.csv "
                         "--raw R.csv --truth T.csv",
                         kRawExample),
             0);
  const Table raw = read_table(path("R.csv"));
  EXPECT_EQ(raw[0][1], "AI-01");  // the acquisition's names
  EXPECT_EQ(raw[0][4], "s1_sg2_leg1");
  EXPECT_EQ(raw[0].back(), "FBG-REF");
  run_expect(fmt::format("reconstruct --config '{}' --strains R.csv --tare first:5 --out A.csv", kRawExample), 0);
  reconstruct("--strains S.csv --out B.csv");
  const auto a = beamsense::read_shape_csv(path("A.csv")), b = beamsense::read_shape_csv(path("B.csv"));
  ASSERT_EQ(a.rows.size(), 46u * 6u);  // 5 tare frames + 41 loaded, 5 stations + the tip
  EXPECT_LT(relative_difference(a, b), 1e-9);
  // The offsets found are written beside the shapes; reading them back gives the same bytes.
  const Table tare = read_table(path("A.tare.csv"));
  EXPECT_EQ(tare[0], (std::vector<std::string>{"channel", "offset", "unit"}));
  EXPECT_EQ(tare[1][0], "s1_sg1_leg1");
  EXPECT_EQ(tare[1][2], "mV/V");
  run_expect(fmt::format("reconstruct --config '{}' --strains R.csv --tare A.tare.csv --out A2.csv", kRawExample), 0);
  EXPECT_EQ(read_text(path("A2.csv")), read_text(path("A.csv")));
  // The same raw channels in HDF5 (per-column units) give the same bytes.
  run_expect(fmt::format("simulate --config '{}' --load Fz=-8000,Fy=-5000,Mt=800 --history sin:period=2,duration=2 "
                         "--dt 0.05 --noise 0.01 --tare-frames 5 --raw-offsets --temperature-ramp 2 --raw R.h5",
                         kRawExample),
             0);
  run_expect(fmt::format("reconstruct --config '{}' --strains R.h5 --tare first:5 --out A3.csv", kRawExample), 0);
  EXPECT_EQ(read_text(path("A3.csv")), read_text(path("A.csv")));
  // Without the tare the offsets (and the temperature) spoil the shape.
  const Result untared = run(fmt::format("reconstruct --config '{}' --strains R.csv --out U.csv", kRawExample));
  EXPECT_TRUE(untared.status == 0 || untared.status == 3) << untared.err;
  EXPECT_GT(relative_difference(beamsense::read_shape_csv(path("U.csv")), b), 0.01);
}

TEST_F(Cli, BadRawInputIsFlaggedByChannelOrRefusedByName) {
  const std::string load = "--load Fz=-8000,Fy=-5000,Mt=800";  // within the gratings' windows
  run_expect(fmt::format("simulate --config '{}' {} --frames 4 --raw R.csv", kRawExample, load), 0);
  Table table = read_table(path("R.csv"));
  table[2][column(table, "s2_sg1_leg2")] = "80";          // 80 mV/V: beyond the leg's range
  table[3][column(table, "s4_fo1_wavelength")] = "1500";  // outside the grating's window
  write_table(path("R.csv"), table);
  const Result r = run_expect(fmt::format("reconstruct --config '{}' --strains R.csv --out O.csv", kRawExample), 3);
  EXPECT_NE(r.err.find("R.csv:3: frame at time 1 flagged: channel s2_sg1_axial is nan"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("R.csv:4: frame at time 2 flagged: channel s4_fo1_axial is nan"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("reconstructed 4 frames, 2 flagged"), std::string::npos) << r.err;
  // With the fault monitor the failed rosette's channels are left out as dropouts and logged.
  run(fmt::format("reconstruct --config '{}' --strains R.csv --faults --out F.csv", kRawExample));
  const std::string log = read_text(path("F.faults.csv"));
  EXPECT_NE(log.find("1,s2_sg1_axial,"), std::string::npos) << log;
  EXPECT_NE(log.find("dropout"), std::string::npos) << log;
  EXPECT_NE(log.find("2,s4_fo1_axial,"), std::string::npos) << log;

  // The reference grating's column missing: refused before anything is written.
  for (auto& row : table) row.pop_back();
  write_table(path("R.csv"), table);
  const Result missing =
      run_expect(fmt::format("reconstruct --config '{}' --strains R.csv --out O.csv", kRawExample), 2);
  EXPECT_NE(missing.err.find("FBG-REF"), std::string::npos) << missing.err;
  EXPECT_NE(read_text(path("O.csv")).size(), 0u);  // the earlier output is still there
  run_expect(fmt::format("simulate --config '{}' {} --frames 3 --raw R.csv", kRawExample, load), 0);
  const Result window =
      run_expect(fmt::format("reconstruct --config '{}' --strains R.csv --tare first:9 --out O.csv", kRawExample), 2);
  EXPECT_NE(window.err.find("--tare first:9: R.csv has only 3 frames"), std::string::npos) << window.err;
  const Result clash = run_expect(
      fmt::format("reconstruct --config '{}' --strains R.csv --tare first:1 --tare-out O.csv --out O.csv", kRawExample), 2);
  EXPECT_NE(clash.err.find("--tare-out names the same file 'O.csv' as --out"), std::string::npos) << clash.err;
  const Result micro = run_expect(
      fmt::format("reconstruct --config '{}' --strains R.csv --microstrain --out O.csv", kRawExample), 2);
  EXPECT_NE(micro.err.find("--microstrain: R.csv carries raw channels"), std::string::npos) << micro.err;
  const Result no_raw = run_expect(fmt::format("simulate --config '{}' {} --raw X.csv", kExample, kLoadCase1), 2);
  EXPECT_NE(no_raw.err.find("describes no raw channels"), std::string::npos) << no_raw.err;
}

TEST_F(Cli, ReconstructFaultsIsolatesABiasedChannelAndLogsIt) {
  // The 5-sensor beam with 3 modes on 5 stations (redundancy everywhere), a gauge noise floor
  // of 2e-6 and a bias of 10 sigma on s3_sg1_axial from t = 200 s.
  std::string text = read_text(BEAMSENSE_SOURCE_DIR "/examples/circular-beam-5-sensors.yaml");
  for (std::size_t at = text.find("count: 5"); at != std::string::npos; at = text.find("count: 5"))
    text.replace(at, 8, "count: 3");
  text += "\nfaults: {sigma_axial: 2.0e-6, sigma_shear: 2.0e-6, restore_frames: 100}\n";
  {
    std::ofstream(path("c.yaml")) << text;
  }
  run_expect("simulate -c c.yaml --load Fy=60,Fz=150,Mt=40 --noise-sigma 2e-6 --frames 400 --strains S.csv", 0);
  Table table = read_table(path("S.csv"));
  const std::size_t c = column(table, "s3_sg1_axial");
  for (std::size_t row = 201; row < table.size(); ++row)
    table[row][c] = fmt::format("{:.17g}", std::stod(table[row][c]) + 2e-5);
  write_table(path("S.csv"), table);

  const Result r = run_expect("reconstruct -c c.yaml --strains S.csv --out O.csv --faults --fault-log F.csv", 0);
  EXPECT_NE(r.err.find("1 channel left out at the end"), std::string::npos) << r.err;
  const Table log = read_table(path("F.csv"));
  ASSERT_GE(log.size(), 3u);
  EXPECT_EQ(log[0], (std::vector<std::string>{"time", "channel", "event", "statistic", "cause"}));
  EXPECT_EQ(log[1][1], "s3_sg1_axial");
  EXPECT_EQ(log[1][2], "detected");
  EXPECT_EQ(log[2][1], "s3_sg1_axial");
  EXPECT_EQ(log[2][2], "isolated");
  EXPECT_EQ(log[2][4], "bias");
  const double t = std::stod(log[2][0]);
  EXPECT_GE(t, 200.0);
  EXPECT_LE(t, 250.0);
  EXPECT_GE(std::stod(log[2][3]), 20.0);  // the CUSUM crossed its threshold

  // The shape CSV's last column counts the channels left out: 0 before, 1 after the isolation.
  const Table shape = read_table(path("O.csv"));
  ASSERT_EQ(shape[0].back(), "excluded");
  for (std::size_t row = 1; row < shape.size(); ++row) {
    const double time = std::stod(shape[row][0]);
    EXPECT_EQ(shape[row].back(), time <= t ? "0" : "1") << "row " << row;
  }
  // --fault-log alone is refused.
  const Result bad = run_expect("reconstruct -c c.yaml --strains S.csv --out O2.csv --fault-log G.csv", 2);
  EXPECT_NE(bad.err.find("--fault-log needs --faults"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(path("O2.csv")));
}

// Pins: a finite reading of 1e308 overflowed the solve into NaN shapes with "0 flagged" and the
// writer printed "-nan"; it is flagged (ModelOptions::max_abs_strain, options.max_strain) and
// counted like a NaN reading: one such channel is left out of its frame (issue 10), two at
// different stations make the frame "nan".
TEST_F(Cli, ImplausibleReadingIsFlaggedAndCountedAndWrittenNan) {
  simulate(kLoadCase1 + " --frames 3 --strains S.csv");
  Table table = read_table(path("S.csv"));
  ASSERT_EQ(table.size(), 4u);
  table[2][column(table, "s1_sg1_axial")] = "1e308";  // file row 3: the frame at time 1
  table[3][column(table, "s1_sg1_axial")] = "-1e308";  // file row 4: two stations, no plan
  table[3][column(table, "s3_sg2_axial")] = "1e300";
  write_table(path("S.csv"), table);

  const Result r = reconstruct("--strains S.csv --out O.csv", 3);
  EXPECT_NE(r.err.find("S.csv:3: frame at time 1 flagged: channel s1_sg1_axial is 1e+308 (left out)"),
            std::string::npos) << r.err;
  EXPECT_NE(r.err.find("S.csv:4: frame at time 2 flagged: channel s1_sg1_axial is -1e+308"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("reconstructed 3 frames, 2 flagged"), std::string::npos) << r.err;
  const std::string out = read_text(path("O.csv"));
  EXPECT_EQ(out.find("-nan"), std::string::npos);
  const auto shape = beamsense::read_shape_csv(path("O.csv"));
  ASSERT_EQ(shape.rows.size(), 18u);
  for (std::size_t i = 0; i < 18; ++i)
    EXPECT_EQ(std::isnan(shape.rows[i].w), shape.rows[i].time == 2.0) << i;
  EXPECT_NE(out.find("\n2,0.045,nan,nan,nan\n"), std::string::npos) << out.substr(0, 600);

  // The config's options.max_strain drives the same check: a limit below every reading flags all.
  std::string yaml = read_text(kExample);
  yaml.replace(yaml.find("options:\n"), 9, "options:\n  max_strain: 1e-12\n");
  write_text(path("strict.yaml"), yaml);
  simulate(kLoadCase1 + " --frames 2 --strains S2.csv");
  const Result strict = run_expect("reconstruct --config strict.yaml --strains S2.csv --out O2.csv", 3);
  EXPECT_NE(strict.err.find("reconstructed 2 frames, 2 flagged"), std::string::npos) << strict.err;
}

// Pins: `--at ''` (or an empty element) added a point at xi = 0; it is a command-line error
// naming the option, and nothing is written.
TEST_F(Cli, EmptyElementOfAListOptionIsAnErrorNamingIt) {
  simulate(kLoadCase1 + " --strains S.csv");
  for (const std::string at : {"''", "' '", "0.5,,0.7", "0.5,"}) {
    const Result r = reconstruct("--strains S.csv --out O.csv --at " + at, 105);  // CLI11's ValidationError
    EXPECT_NE(r.err.find("--at: an empty element"), std::string::npos) << at << "\n" << r.err;
    EXPECT_FALSE(fs::exists(path("O.csv"))) << at;
  }
  reconstruct("--strains S.csv --out O.csv --at 0.5,0.7", 0);  // the valid list still works
  EXPECT_EQ(beamsense::read_shape_csv(path("O.csv")).rows.size(), 8u);
}

// Pins: `--strains /dev/zero` and `-c /dev/urandom` grew memory until killed; both are input
// errors (exit 2) at the line-length and file-size limits.
TEST_F(Cli, EndlessInputsAreBoundedInputErrors) {
  Result r = reconstruct("--strains /dev/zero --out O.csv", 2);
  EXPECT_NE(r.err.find("beamsense: error: /dev/zero:1: the line is longer than 1048576 bytes"), std::string::npos)
      << r.err.substr(0, 500);
  r = run_expect("reconstruct -c /dev/urandom --strains S.csv --out O.csv", 2);
  EXPECT_NE(r.err.find("beamsense: error: /dev/urandom: the file is larger than"), std::string::npos)
      << r.err.substr(0, 500);
  EXPECT_LT(r.err.size(), 400u);
}

// Pins: `serve --blade`, `simulate --history` and an output URI echoed a long value whole.
TEST_F(Cli, LongOptionValuesAreCutInMessages) {
  const std::string long_value(100000, 'x');
  for (const std::string& args :
       {fmt::format("serve --blade {}", long_value), fmt::format("serve --blade config={}", long_value),
        fmt::format("simulate --config '{}' --load Fy=1 --history sin:{}=1 --dt 1 --strains S.csv", kExample, long_value),
        fmt::format("simulate --config '{}' --load Fy=1 --history {} --dt 1 --strains S.csv", kExample, long_value)}) {
    const Result r = run(args);
    EXPECT_EQ(r.status, 2) << args.substr(0, 80) << "\n" << r.err.substr(0, 500);
    EXPECT_LT(r.err.size(), 700u) << r.err.substr(0, 700);
    EXPECT_NE(r.err.find("...'"), std::string::npos) << r.err.substr(0, 700);
  }
}

TEST_F(Cli, BadLoadTokenIsNamed) {
  Result r = run_expect(fmt::format("simulate --config '{}' --load Fy=-10000,Fx=5 --strains S.csv", kExample), 2);
  EXPECT_NE(r.err.find("beamsense: error: --load: bad token 'Fx=5'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("Fy, Fz [N] and Mt [N m]"), std::string::npos) << r.err;
  r = run_expect(fmt::format("simulate --config '{}' --load Fz=1e4kN --strains S.csv", kExample), 2);
  EXPECT_NE(r.err.find("'Fz=1e4kN'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("S.csv")));
  EXPECT_EQ(temporaries(), std::vector<std::string>{});
}

TEST_F(Cli, SimulateWithoutMaterialNamesTheConfig) {
  std::string yaml = read_text(kExample);
  const std::size_t from = yaml.find("\nmaterial:"), to = yaml.find("\nstations:");
  ASSERT_TRUE(from != std::string::npos && to != std::string::npos && from < to);
  yaml.erase(from, to - from);
  write_text(path("nomat.yaml"), yaml);

  const Result r = run_expect("simulate --config nomat.yaml " + kLoadCase1 + " --strains S.csv --truth T.csv", 2);
  EXPECT_NE(r.err.find("nomat.yaml"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("material"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("S.csv")));
  EXPECT_FALSE(fs::exists(path("T.csv")));

  // reconstruct does not need a material
  simulate(kLoadCase1 + " --strains S.csv");
  run_expect("reconstruct --config nomat.yaml --strains S.csv --out O.csv", 0);
}

TEST_F(Cli, AtAddsRowsAfterStationsAndOutputPoints) {
  simulate(kLoadCase1 + " --strains S.csv --truth T.csv --at 0.91,0.7");
  const auto truth = beamsense::read_shape_csv(path("T.csv"));
  EXPECT_EQ(xis(truth), (std::vector<double>{0.045, 0.090, 0.135, 0.270, 0.540, 0.91, 0.91, 0.7}));

  reconstruct("--strains S.csv --out O.csv --at 0.7");
  const auto shape = beamsense::read_shape_csv(path("O.csv"));
  ASSERT_EQ(xis(shape), (std::vector<double>{0.045, 0.090, 0.135, 0.270, 0.540, 0.91, 0.7}));
  EXPECT_NEAR(shape.rows[6].w, truth.rows[7].w, 0.001 * std::abs(truth.rows[7].w));
}

TEST_F(Cli, NoiseIsReproducibleBySeedAndBounded) {
  simulate(kLoadCase1 + " --strains clean.csv");
  simulate(kLoadCase1 + " --noise 0.05 --seed 7 --strains a.csv");
  simulate(kLoadCase1 + " --noise 0.05 --seed 7 --strains b.csv");
  simulate(kLoadCase1 + " --noise 0.05 --seed 8 --strains c.csv");
  EXPECT_EQ(read_text(path("a.csv")), read_text(path("b.csv")));
  EXPECT_NE(read_text(path("a.csv")), read_text(path("c.csv")));

  const auto names = beamsense::load_config(kExample).layout.channel_names();
  const auto clean = beamsense::read_strain_csv(path("clean.csv"), names);
  const auto noisy = beamsense::read_strain_csv(path("a.csv"), names);
  ASSERT_EQ(noisy.values.rows(), 1);
  int changed = 0;
  for (Eigen::Index k = 0; k < clean.values.cols(); ++k) {
    const double x = clean.values(0, k), y = noisy.values(0, k);
    if (x == 0.0) continue;
    EXPECT_LE(std::abs(y / x - 1.0), 0.05 + 1e-12) << names[static_cast<std::size_t>(k)];
    changed += y != x;
  }
  EXPECT_GT(changed, 10);
}

TEST_F(Cli, FramesWritesOneBlockPerFrameWithFreshNoise) {
  simulate(kLoadCase1 + " --frames 3 --noise 0.01 --seed 3 --strains S.csv --truth T.csv");
  const auto names = beamsense::load_config(kExample).layout.channel_names();
  const auto strains = beamsense::read_strain_csv(path("S.csv"), names);
  EXPECT_EQ(strains.time, (std::vector<double>{0.0, 1.0, 2.0}));
  ASSERT_EQ(strains.values.rows(), 3);
  EXPECT_NE(strains.values(0, 0), strains.values(1, 0));
  EXPECT_NE(strains.values(1, 0), strains.values(2, 0));

  const auto truth = beamsense::read_shape_csv(path("T.csv"));
  ASSERT_EQ(truth.rows.size(), 18u);
  for (std::size_t i = 0; i < 18; ++i) {
    EXPECT_EQ(truth.rows[i].time, static_cast<double>(i / 6));
    EXPECT_EQ(truth.rows[i].w, truth.rows[i % 6].w);
  }
}

TEST_F(Cli, ExactKinematicsAddsTheAxialDisplacement) {
  simulate(kLoadCase1 + " --strains S.csv");
  reconstruct("--strains S.csv --out O.csv --kinematics exact");
  EXPECT_EQ(split(read_text(path("O.csv")), '\n').at(0), "time,xi,v,w,phi,u");
  const auto shape = beamsense::read_shape_csv(path("O.csv"));
  ASSERT_TRUE(shape.has_u);
  EXPECT_LT(shape.rows.back().u, 0.0);  // the bent axis shortens its projection on xi

  const Result bad = reconstruct("--strains S.csv --out O.csv --kinematics straight", 105);
  EXPECT_NE(bad.err.find("'straight' is not one of small-slope|exact"), std::string::npos) << bad.err;
}

TEST_F(Cli, MicrostrainInputGivesTheSameShape) {
  simulate(kLoadCase1 + " --strains S.csv");
  reconstruct("--strains S.csv --out O.csv");
  Table table = read_table(path("S.csv"));
  for (std::size_t k = 1; k < table[1].size(); ++k) table[1][k] = fmt::format("{}", std::stod(table[1][k]) * 1e6);
  write_table(path("micro.csv"), table);
  reconstruct("--strains micro.csv --out micro-out.csv --microstrain");
  const auto a = beamsense::read_shape_csv(path("O.csv"));
  const auto b = beamsense::read_shape_csv(path("micro-out.csv"));
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (std::size_t i = 0; i < a.rows.size(); ++i) EXPECT_NEAR(b.rows[i].w, a.rows[i].w, 1e-12);
}

TEST_F(Cli, MissingInputFilesAreNamed) {
  Result r = reconstruct("--strains nowhere.csv --out O.csv", 2);
  EXPECT_NE(r.err.find("beamsense: error: nowhere.csv"), std::string::npos) << r.err;
  r = run_expect("reconstruct --config absent.yaml --strains S.csv --out O.csv", 2);
  EXPECT_NE(r.err.find("absent.yaml"), std::string::npos) << r.err;
  r = run_expect("compare --shape none.csv --truth none2.csv", 2);
  EXPECT_NE(r.err.find("none.csv"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("O.csv")));
}

TEST_F(Cli, VersionHelpAndParseErrors) {
  Result r = run_expect("--version", 0);
  EXPECT_EQ(r.out.rfind("beamsense 0.", 0), 0u) << r.out;
  r = run_expect("simulate --help", 0);
  EXPECT_NE(r.out.find("Mt [N m]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--frames"), std::string::npos) << r.out;
  r = run_expect("reconstruct --help", 0);
  EXPECT_NE(r.out.find("xi [m]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 reconstruct flagged"), std::string::npos) << r.out;
  r = run("reconstruct --config c.yaml --strains S.csv --out O.csv --bogus");
  EXPECT_GE(r.status, 100) << r.err;
  EXPECT_NE(r.err.find("--bogus"), std::string::npos) << r.err;
  r = run("");
  EXPECT_GE(r.status, 100) << r.err;
}

TEST_F(Cli, ParallelBatchPathWritesTheOneLoopsBytesAndMessagesInOrder) {
  // 30000 frames: 8 chunks of 4096, handed to 2 and 3 workers; flagged frames and a time
  // warning in different chunks. Every thread count gives the one loop's bytes and stderr,
  // as a shape CSV and as an HDF5 shape file.
  simulate(kLoadCase1 + " --noise 0.01 --frames 30000 --strains S.csv");
  Table table = read_table(path("S.csv"));
  table[1000][column(table, "s2_fo1_axial")] = "nan";    // left out
  table[9000][column(table, "s1_sg1_axial")] = "nan";    // two failed readings: NaN frame
  table[9000][column(table, "s4_fo1_axial")] = "inf";
  table[20000][0] = "5";                                  // time goes back
  table[29990][column(table, "s3_sg2_shear")] = "1e9";   // implausible, in the last chunk
  write_table(path("S.csv"), table);
  for (const std::string kinematics : {"small-slope", "exact"}) {
    const std::string args = fmt::format("--strains S.csv --kinematics {}", kinematics);
    const Result one = reconstruct(args + " --threads 1 --out O1.csv", 3);
    const Result one_h5 = reconstruct(args + " --threads 1 --out O1.h5", 3);
    for (const int threads : {2, 3}) {
      const Result many = reconstruct(fmt::format("{} --threads {} --out O{}.csv", args, threads, threads), 3);
      EXPECT_EQ(read_text(path(fmt::format("O{}.csv", threads))), read_text(path("O1.csv"))) << kinematics << threads;
      EXPECT_EQ(many.err, one.err) << kinematics << threads;
      // The HDF5 shape file too (no time stamps in it: the same bytes).
      const Result many_h5 = reconstruct(fmt::format("{} --threads {} --out O{}.h5", args, threads, threads), 3);
      EXPECT_EQ(read_text(path(fmt::format("O{}.h5", threads))), read_text(path("O1.h5"))) << kinematics << threads;
      EXPECT_EQ(many_h5.err, one_h5.err) << kinematics << threads;
    }
    EXPECT_NE(one.err.find("S.csv:20001: time 5 is not greater"), std::string::npos) << one.err;
    EXPECT_NE(one.err.find("reconstructed 30000 frames, 3 flagged"), std::string::npos) << one.err;
    // In file order: the times of the output rows are those of the input rows.
    const auto shape = beamsense::read_shape_csv(path("O2.csv"));
    ASSERT_EQ(shape.rows.size(), 30000u * 6u);
    for (std::size_t f = 0; f < 30000; f += 997)
      EXPECT_EQ(fmt::format("{}", shape.rows[6 * f].time), table[f + 1][0]) << f;
  }
  // A malformed row in a later chunk: nothing is written, as with one loop, and the messages
  // before the error are the loop's (the workers parse; the error comes out in file order).
  table[25000][1] = "x";
  write_table(path("S.csv"), table);
  fs::remove(path("O1.csv"));
  fs::remove(path("O2.csv"));
  const Result bad_one = reconstruct("--strains S.csv --threads 1 --out O1.csv", 2);
  for (const int threads : {2, 3}) {
    const Result bad = reconstruct(fmt::format("--strains S.csv --threads {} --out O2.csv", threads), 2);
    EXPECT_NE(bad.err.find("S.csv:25001: column 2"), std::string::npos) << bad.err;
    EXPECT_NE(bad.err.find("S.csv:20001: time 5 is not greater"), std::string::npos) << bad.err;
    EXPECT_EQ(bad.err, bad_one.err) << threads;
    EXPECT_FALSE(fs::exists(path("O2.csv")));
  }
  EXPECT_FALSE(fs::exists(path("O1.csv")));
  // A line beyond the length limit in a later chunk: the same.
  table[25000][1] = std::string(beamsense::limits::max_csv_line_bytes, '1');
  write_table(path("S.csv"), table);
  const Result long_one = reconstruct("--strains S.csv --threads 1 --out O1.csv", 2);
  const Result long_two = reconstruct("--strains S.csv --threads 2 --out O2.csv", 2);
  EXPECT_NE(long_two.err.find("S.csv:25001: the line is longer than"), std::string::npos) << long_two.err;
  EXPECT_EQ(long_two.err, long_one.err);
  EXPECT_FALSE(fs::exists(path("O2.csv")));
  EXPECT_TRUE(temporaries().empty());
}

TEST_F(Cli, ReconstructLoopDoesNotAllocatePerFrame) {
#ifdef BEAMSENSE_CLI_TEST_ASAN
  GTEST_SKIP() << "valgrind cannot run a sanitizer build";
#endif
  if (std::system("valgrind --version >/dev/null 2>&1") != 0) GTEST_SKIP() << "valgrind not installed";
  simulate(kLoadCase1 + " --noise 0.01 --frames 5 --strains few.csv");
  simulate(kLoadCase1 + " --noise 0.01 --frames 400 --strains many.csv");
  simulate(kLoadCase1 + " --noise 0.01 --frames 10000 --strains chunks.csv");  // 3 chunks of the parallel path
  const auto allocations = [&](const std::string& strains) {
    const Result r = run(fmt::format("reconstruct --config '{}' --strains {} --out O.csv", kExample, strains),
                         "valgrind --error-exitcode=9 ");
    EXPECT_EQ(r.status, 0) << r.err;
    const std::size_t at = r.err.find("total heap usage: ");
    EXPECT_NE(at, std::string::npos) << r.err;
    std::string count = r.err.substr(at + 18, r.err.find(" allocs", at) - at - 18);
    count.erase(std::remove(count.begin(), count.end(), ','), count.end());
    return std::stol(count);
  };
  const long few = allocations("few.csv");
  EXPECT_EQ(few, allocations("many.csv"));
  EXPECT_EQ(few, allocations("chunks.csv"));
}


// ---- modes rotating, multiblade (the rotor layer through the CLI) -------------------------

constexpr double kTwoPi = 2.0 * 3.14159265358979323846;

/// A 1 m aluminium strip, 100 mm x 10 mm: flap far softer than lag, torsion between.
std::string strip_config(const std::string& rotor, const std::string& modes) {
  return fmt::format(R"(beam: {{length: 1.0}}
section: {{type: rectangle, width: 0.1, thickness: 0.01}}
material: {{E: 70e9, G: 26e9, density: 2700}}
stations: [0.2, 0.5]
sensors:
  - {{id: a, kind: rosette, side: top}}
  - {{id: b, kind: rosette, side: bottom}}
modes:
{}
{})",
                     modes, rotor);
}
const std::string kAnalyticModes =
    "  chordwise: {source: analytic, count: 1}\n  flapwise: {source: analytic, count: 2}\n"
    "  torsion: {source: analytic, count: 1}";
const std::string kFileModes =
    "  chordwise: {source: file, path: modes.yaml, count: 1}\n"
    "  flapwise: {source: file, path: modes.yaml, count: 3}\n"
    "  torsion: {source: file, path: modes.yaml, count: 1}";

/// The strip's uniform blade, computed here from the section (independently of the CLI).
beamsense::RotatingBeamSolver strip_solver() {
  const beamsense::RectangleSection section(0.1, 0.01);
  const double E = 70e9, G = 26e9, rho = 2700;
  const beamsense::SectionProperties p = section.properties(E / (2 * G) - 1);
  beamsense::BladeSection s;
  s.ei_flap = E * p.second_moment_zeta;
  s.ei_lag = E * p.second_moment_eta;
  s.gj = G * p.torsion_constant;
  s.mass = rho * p.area;
  s.i_flap = rho * p.second_moment_zeta;
  s.i_lag = rho * p.second_moment_eta;
  return beamsense::RotatingBeamSolver(beamsense::BladeProperties::uniform(1.0, s), {40});
}

TEST_F(Cli, ModesRotatingWritesModesAConfigLoadsWithTheSolversFrequencies) {
  write_text(path("c.yaml"), strip_config("rotor: {omega: 30, hub_radius: 0.1, blades: 4}", kAnalyticModes));
  const Result r = run_expect("modes rotating --config c.yaml --out modes.yaml --modes 8 --campbell camp.csv", 0);
  write_text(path("uses.yaml"), strip_config("", kFileModes));
  const beamsense::Config config = beamsense::load_config(path("uses.yaml"));
  const beamsense::ModeSets sets = beamsense::make_modes(config);
  ASSERT_EQ(sets.flapwise->count(), 3);

  const beamsense::RotatingBeamModes expected = strip_solver().solve({30.0, 0.1, 0.0}, 8);
  using D = beamsense::BladeModeDirection;
  const std::pair<D, const beamsense::ModeSet*> sets_by_direction[] = {
      {D::flapwise, sets.flapwise.get()}, {D::chordwise, sets.chordwise.get()}, {D::torsion, sets.torsion.get()}};
  for (const auto& [direction, set] : sets_by_direction) {
    const std::vector<double> want = expected.frequencies_hz(direction);
    const std::vector<double> got = set->frequencies_hz();
    ASSERT_EQ(got.size(), static_cast<std::size_t>(set->count())) << beamsense::to_string(direction);
    // The config's J is the section analysis's, within 1.5e-5 of the series used here
    // (docs/section.md, 10:1 rectangle at t/8); bending stiffness and mass are exact in both.
    const double tol = direction == D::torsion ? 2e-5 : 1e-9;
    for (std::size_t i = 0; i < got.size(); ++i)
      EXPECT_NEAR(got[i], want.at(i), tol * want.at(i)) << beamsense::to_string(direction) << " " << i;
  }
  // The first flap mode's shape: +1 at the tip, 0 at the root.
  Eigen::VectorXd n(3);
  sets.flapwise->evaluate(1.0, 0, n);
  EXPECT_NEAR(n[0], 1.0, 1e-9);
  sets.flapwise->evaluate(0.0, 0, n);
  EXPECT_NEAR(n[0], 0.0, 1e-12);

  // The table: mode 1 is flapwise at f / (omega / 2 pi) per rev.
  const std::vector<std::string> row = line_starting(r.out, "1");
  ASSERT_GE(row.size(), 4u) << r.out;
  EXPECT_EQ(row[1], "flapwise");
  EXPECT_NEAR(std::stod(row[3]), expected.frequency_hz(0) / (30.0 / kTwoPi), 1e-4);

  // Campbell: 25 speeds from 0 to 1.2 omega, 8 modes each.
  const Table camp = read_table(path("camp.csv"));
  ASSERT_EQ(camp.size(), 1u + 25u * 8u);
  EXPECT_EQ(camp[0], (std::vector<std::string>{"omega", "mode", "direction", "frequency_hz"}));
  EXPECT_EQ(std::stod(camp[1][0]), 0.0);
  EXPECT_NEAR(std::stod(camp.back()[0]), 36.0, 1e-12);
  EXPECT_TRUE(temporaries().empty());
}

TEST_F(Cli, ModesRotatingNonRotatingUniformFlapIsTheCantileverFrequency) {
  write_text(path("c.yaml"), strip_config("", kAnalyticModes));
  run_expect("modes rotating --config c.yaml --out modes.yaml --modes 6", 0);
  write_text(path("uses.yaml"), strip_config("", "  flapwise: {source: file, path: modes.yaml, count: 1}"));
  const std::vector<double> f = beamsense::make_modes(beamsense::load_config(path("uses.yaml"))).flapwise->frequencies_hz();
  ASSERT_EQ(f.size(), 1u);
  const double EI = 70e9 * 0.1 * 0.01 * 0.01 * 0.01 / 12.0, m = 2700 * 0.1 * 0.01, L = 1.0;
  const double analytic = 3.5160 * std::sqrt(EI / (m * L * L * L * L)) / kTwoPi;
  EXPECT_NEAR(f[0] / analytic, 1.0, 1e-3) << f[0] << " Hz vs " << analytic << " Hz";
}

TEST_F(Cli, ModesRotatingFailureKeepsExistingFilesAndNamesTheProblem) {
  write_text(path("c.yaml"), strip_config("", kAnalyticModes));
  write_text(path("modes.yaml"), "old");
  write_text(path("camp.csv"), "old");
  Result r = run_expect("modes rotating --config c.yaml --out modes.yaml --campbell camp.csv", 2);
  EXPECT_NE(r.err.find("--campbell: the rotor speed is 0"), std::string::npos) << r.err;
  EXPECT_EQ(read_text(path("modes.yaml")), "old");
  EXPECT_EQ(read_text(path("camp.csv")), "old");

  std::string text = strip_config("", kAnalyticModes);
  text.replace(text.find(", density: 2700"), 15, "");
  write_text(path("nodensity.yaml"), text);
  r = run_expect("modes rotating --config nodensity.yaml --out modes.yaml", 2);
  EXPECT_NE(r.err.find("nodensity.yaml: material: no density"), std::string::npos) << r.err;
  EXPECT_EQ(read_text(path("modes.yaml")), "old");
  EXPECT_TRUE(temporaries().empty());
}

// Pins: `modes rotating --elements 100000` ended in std::bad_alloc (exit 1) and 2000
// elements ran out of 9 GiB (the eigenproblem is dense); `study stations --modes 100000` and
// `study faults --modes 1000000` ended in std::bad_alloc. Each count is capped: just over
// is a command-line error naming the option, just under runs.
TEST_F(Cli, ModeAndElementCountsAreCappedJustUnderAndJustOver) {
  write_text(path("c.yaml"), strip_config("rotor: {omega: 30, hub_radius: 0.1, blades: 4}", kAnalyticModes));
  const int max_elements = beamsense::RotatingBeamOptions::max_elements;
  Result r = run(fmt::format("modes rotating --config c.yaml --out over.yaml --elements {}", max_elements + 1));
  EXPECT_GE(r.status, 100) << r.err;
  EXPECT_NE(r.err.find("--elements"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("over.yaml")));
  r = run_expect(fmt::format("modes rotating --config c.yaml --out under.yaml --elements {}", max_elements), 0);
  EXPECT_TRUE(fs::exists(path("under.yaml")));

  const int max_modes = beamsense::limits::max_modes_per_direction;
  for (const char* study : {"stations", "faults"}) {
    r = run(fmt::format("study {} --config '{}' --out st --modes {}", study, kExample, max_modes + 1));
    EXPECT_GE(r.status, 100) << study << "\n" << r.err;
    EXPECT_NE(r.err.find("--modes"), std::string::npos) << r.err;
    // Just under: the models are made (199 modes per direction and the example's static torsion
    // shape: 200 shapes); `stations` tabulates them as underdetermined, `faults` refuses the count
    // as an input error (more torsion modes than stations); neither is an internal error.
    r = run_expect(fmt::format("study {} --config '{}' --out st --modes {}", study, kExample, max_modes - 1),
                   std::string_view(study) == "stations" ? 0 : 2);
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
    // 200 modes and the static shape are over the limit: an input error that says so.
    r = run_expect(fmt::format("study {} --config '{}' --out st --modes {}", study, kExample, max_modes), 2);
    EXPECT_NE(r.err.find("static"), std::string::npos) << r.err;
  }
  r = run(fmt::format("study modes --config '{}' --out st --max-modes {}", kExample, max_modes + 1));
  EXPECT_GE(r.status, 100) << r.err;
  EXPECT_NE(r.err.find("--max-modes"), std::string::npos) << r.err;
  r = run(fmt::format("fe modes --config '{}' --count {}", kExample, 3 * max_modes + 1));
  EXPECT_GE(r.status, 100) << r.err;
  EXPECT_NE(r.err.find("--count"), std::string::npos) << r.err;
  r = run(fmt::format("fe dynamic --config '{}' --modes {}", kExample, 3 * max_modes + 1));
  EXPECT_GE(r.status, 100) << r.err;
  EXPECT_NE(r.err.find("--modes"), std::string::npos) << r.err;
}

TEST_F(Cli, ModesRotatingUsesTheBladePropertiesTableAndTheOmegaOption) {
  // A tapered blade from the table, solved at --omega 50 (the config says 30), hub 0.2 m.
  const std::string table = R"(blade_properties:
  xi: [0, 0.4, 1.0]
  ei_flap: [900, 600, 300]
  ei_lag: [60000, 50000, 40000]
  gj: [900, 800, 700]
  mass: [3.2, 2.7, 2.2]
  i_flap: [2e-5, 2e-5, 2e-5]
  i_lag: [2e-3, 2e-3, 2e-3]
  cg_offset: [0.001, 0.0, -0.001])";
  write_text(path("c.yaml"),
             strip_config("rotor: {omega: 30, hub_radius: 0.2, precone_deg: 2}\n" + table, kAnalyticModes));
  run_expect("modes rotating --config c.yaml --out modes.yaml --modes 6 --omega 50 --elements 30", 0);
  write_text(path("uses.yaml"), strip_config("", "  flapwise: {source: file, path: modes.yaml, count: 2}"));
  const std::vector<double> got =
      beamsense::make_modes(beamsense::load_config(path("uses.yaml"))).flapwise->frequencies_hz();

  beamsense::BladeProperties blade;
  blade.length = 1.0;
  const double xi[] = {0, 0.4, 1.0}, ei_flap[] = {900, 600, 300}, ei_lag[] = {60000, 50000, 40000},
               gj[] = {900, 800, 700}, mass[] = {3.2, 2.7, 2.2}, cg[] = {0.001, 0.0, -0.001};
  for (int i = 0; i < 3; ++i)
    blade.sections.push_back({xi[i], ei_flap[i], ei_lag[i], gj[i], mass[i], 2e-5, 2e-3, 0.0, cg[i]});
  const beamsense::RotatingBeamSolver solver(blade, {30});
  const std::vector<double> want =
      solver.solve({50.0, 0.2, 2.0 * 3.14159265358979323846 / 180.0}, 6).frequencies_hz(beamsense::BladeModeDirection::flapwise);
  ASSERT_EQ(got.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) EXPECT_NEAR(got[i], want.at(i), 1e-9 * want.at(i)) << i;
  // Not the config's omega: at 30 rad/s the first flap frequency is lower.
  const double at30 =
      solver.solve({30.0, 0.2, 2.0 * 3.14159265358979323846 / 180.0}, 6).frequencies_hz(beamsense::BladeModeDirection::flapwise)[0];
  EXPECT_GT(got[0], at30 * 1.01);
}

/// Four blades, 16 frames per revolution over 2 revolutions (33 frames), points xi = 0.5 and 1.0:
/// v = C xi (collective only), w = xi (A cos psi_k + B sin psi_k) (1/rev, cyclic only),
/// phi = D xi cos(2 psi_k) (2/rev: on 4 blades the differential only).
constexpr double kA = 0.05, kB = -0.02, kC = 0.01, kD = 0.003;
constexpr int kPerRev = 16, kFrames = 33;  // 32 steps: exactly 2 revolutions
double psi1_at(int f) { return kTwoPi * f / kPerRev + 0.1; }

void write_blades(const fs::path& dir, int blades = 4) {
  std::string az = "time,azimuth\n";
  for (int f = 0; f < kFrames; ++f) az += fmt::format("{:.17g},{:.17g}\n", 0.01 * f, std::fmod(psi1_at(f), kTwoPi));
  write_text(dir / "az.csv", az);
  for (int k = 0; k < blades; ++k) {
    beamsense::ShapeCsvWriter out(dir / fmt::format("b{}.csv", k + 1));
    for (int f = 0; f < kFrames; ++f) {
      const double psi = psi1_at(f) + kTwoPi * k / blades;
      for (const double xi : {0.5, 1.0})
        out.write(beamsense::ShapeRow{0.01 * f, xi, kC * xi, xi * (kA * std::cos(psi) + kB * std::sin(psi)),
                                      kD * xi * std::cos(2 * psi)});
    }
    out.commit();
  }
}

TEST_F(Cli, MultibladeSeparatesCollectiveCyclicAndDifferential) {
  write_blades(dir_);
  write_text(path("c.yaml"), strip_config("rotor: {hub_radius: 0.25, blades: 4}", kAnalyticModes));
  const Result r =
      run_expect("multiblade --azimuth az.csv --shapes b1.csv,b2.csv,b3.csv,b4.csv --out mbc.csv --tpp tpp.csv "
                 "--config c.yaml --harmonics 3",
                 0);
  const Table t = read_table(path("mbc.csv"));
  ASSERT_EQ(t.size(), 1u + 2u * kFrames);
  EXPECT_EQ(t[0], (std::vector<std::string>{"time", "xi", "v_0", "v_1c", "v_1s", "v_d", "w_0", "w_1c", "w_1s", "w_d",
                                            "phi_0", "phi_1c", "phi_1s", "phi_d"}));
  const auto at = [&](std::size_t row, const std::string& name) { return std::stod(t[row].at(column(t, name))); };
  for (std::size_t row = 1; row < t.size(); ++row) {
    const int f = static_cast<int>((row - 1) / 2);
    const double xi = at(row, "xi");
    EXPECT_NEAR(at(row, "time"), 0.01 * f, 1e-15);
    EXPECT_NEAR(at(row, "v_0"), kC * xi, 1e-14);
    for (const char* zero : {"v_1c", "v_1s", "v_d", "w_0", "w_d", "phi_0", "phi_1c", "phi_1s"})
      EXPECT_NEAR(at(row, zero), 0.0, 1e-14) << zero << " row " << row;
    EXPECT_NEAR(at(row, "w_1c"), kA * xi, 1e-14);
    EXPECT_NEAR(at(row, "w_1s"), kB * xi, 1e-14);
    EXPECT_NEAR(at(row, "phi_d"), kD * xi * std::cos(2 * psi1_at(f)), 1e-14);
  }
  // Tip-path plane: tip heights over the radius hub + L = 1.25 m of the config.
  const Table tpp = read_table(path("tpp.csv"));
  ASSERT_EQ(tpp.size(), 1u + kFrames);
  EXPECT_EQ(tpp[0], (std::vector<std::string>{"time", "coning", "longitudinal", "lateral"}));
  for (std::size_t row = 1; row < tpp.size(); ++row) {
    EXPECT_NEAR(std::stod(tpp[row][1]), 0.0, 1e-14);
    EXPECT_NEAR(std::stod(tpp[row][2]), kA / 1.25, 1e-14);
    EXPECT_NEAR(std::stod(tpp[row][3]), kB / 1.25, 1e-14);
  }
  // Per-rev harmonics of blade 1's tip over the 2 complete revolutions:
  // words: blade q revs mean amp1 phase1 amp2 phase2 amp3 phase3.
  // Blade 2's w over its own azimuth psi_1 + pi/2 has blade 1's amplitude and phase.
  std::vector<std::string> w, phi, w2;
  for (const std::string& line : split(r.out, '\n')) {
    std::istringstream in(line);
    std::vector<std::string> words;
    for (std::string x; in >> x;) words.push_back(x);
    if (words.size() == 10 && words[0] == "1" && words[1] == "w") w = words;
    if (words.size() == 10 && words[0] == "1" && words[1] == "phi") phi = words;
    if (words.size() == 10 && words[0] == "2" && words[1] == "w") w2 = words;
  }
  ASSERT_FALSE(w2.empty()) << r.out;
  EXPECT_NEAR(std::stod(w2[4]), std::hypot(kA, kB), 1e-6);
  EXPECT_NEAR(std::stod(w2[5]), std::atan2(kB, kA), 1e-4);
  ASSERT_FALSE(w.empty()) << r.out;
  ASSERT_FALSE(phi.empty()) << r.out;
  EXPECT_EQ(w[2], "2");
  EXPECT_NEAR(std::stod(w[4]), std::hypot(kA, kB), 1e-6);
  EXPECT_NEAR(std::stod(w[5]), std::atan2(kB, kA), 1e-4);
  EXPECT_NEAR(std::stod(w[6]), 0.0, 1e-9);
  EXPECT_NEAR(std::stod(phi[6]), kD, 1e-8);
  EXPECT_NEAR(std::stod(phi[4]), 0.0, 1e-9);
}

TEST_F(Cli, MultibladeOnThreeBladesWritesNoDifferentialColumn) {
  write_blades(dir_, 3);
  const Result r = run_expect("multiblade --azimuth az.csv --shapes b1.csv,b2.csv,b3.csv --out mbc.csv", 0);
  const Table t = read_table(path("mbc.csv"));
  ASSERT_EQ(t.size(), 1u + 2u * kFrames);
  EXPECT_EQ(t[0], (std::vector<std::string>{"time", "xi", "v_0", "v_1c", "v_1s", "w_0", "w_1c", "w_1s", "phi_0",
                                            "phi_1c", "phi_1s"}));
  for (std::size_t row = 1; row < t.size(); ++row) {
    const double xi = std::stod(t[row][1]);
    EXPECT_NEAR(std::stod(t[row][column(t, "v_0")]), kC * xi, 1e-14);
    EXPECT_NEAR(std::stod(t[row][column(t, "w_1c")]), kA * xi, 1e-14);
    EXPECT_NEAR(std::stod(t[row][column(t, "w_1s")]), kB * xi, 1e-14);
  }
  // Without --tpp the plane goes to stdout, in the CSV's form.
  EXPECT_NE(r.out.find("time,coning,longitudinal,lateral"), std::string::npos) << r.out;
}

TEST_F(Cli, MultibladeRefusesMismatchedBladeFilesNamingFileAndRow) {
  write_blades(dir_);
  // b3's second frame (rows 4-5 of the file) at another outer point.
  Table b3 = read_table(path("b3.csv"));
  b3[4][1] = "0.9";
  write_table(path("b3.csv"), b3);
  write_text(path("mbc.csv"), "old");
  const std::string shapes = "--shapes b1.csv,b2.csv,b3.csv,b4.csv --out mbc.csv";
  Result r = run_expect("multiblade --azimuth az.csv " + shapes, 2);
  EXPECT_NE(r.err.find("b3.csv:5: time 0.01, xi 0.9 differs from b1.csv:5"), std::string::npos) << r.err;
  EXPECT_EQ(read_text(path("mbc.csv")), "old");

  write_blades(dir_);
  Table b2 = read_table(path("b2.csv"));
  b2.pop_back();
  b2.pop_back();
  write_table(path("b2.csv"), b2);
  r = run_expect("multiblade --azimuth az.csv " + shapes, 2);
  EXPECT_NE(r.err.find("b2.csv:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("64 data rows where b1.csv has 66"), std::string::npos) << r.err;

  write_blades(dir_);
  Table az = read_table(path("az.csv"));
  az[3][0] = "0.5";
  write_table(path("az.csv"), az);
  r = run_expect("multiblade --azimuth az.csv " + shapes, 2);
  EXPECT_NE(r.err.find("az.csv:4: time 0.5 where frame 3 of b1.csv is at 0.02"), std::string::npos) << r.err;
  EXPECT_EQ(read_text(path("mbc.csv")), "old");
  EXPECT_TRUE(temporaries().empty());
}

// ---- beamsense section ------------------------------------------------------------------------

const std::string kPrinceton = BEAMSENSE_SOURCE_DIR "/examples/princeton-beam.yaml";

/// The numbers after the first word of the properties row `symbol` (FE, closed form, FE/closed).
std::vector<std::string> property_row(const std::string& out, const std::string& symbol) {
  std::vector<std::string> words = line_starting(out, symbol);
  EXPECT_GE(words.size(), 4u) << "no row " << symbol << " in\n" << out;
  words.resize(std::max<std::size_t>(words.size(), 4));
  return {words[1], words[2], words[3]};
}

double cell_value(const Table& t, std::size_t row, const std::string& name) { return std::stod(t.at(row).at(column(t, name))); }

/// The example config's text with `replace` put in place of the first `what`.
std::string edited_example(const std::string& what, const std::string& replace) {
  std::string text = read_text(kExample);
  const std::size_t at = text.find(what);
  EXPECT_NE(at, std::string::npos) << what;
  return text.replace(at, what.size(), replace);
}

bool has_matplotlib() {
  return std::system("/usr/bin/python3 -c 'import matplotlib, numpy' >/dev/null 2>&1") == 0;
}

TEST_F(Cli, SectionOfTheCircleHasThePolarJAndGEqualToTheRadius) {
  const Result r = run_expect(fmt::format("section --config '{}' --csv S.csv", kExample), 0);
  constexpr double d = 0.0725, R = d / 2, pi = 3.14159265358979323846;
  const std::vector<std::string> J = property_row(r.out, "J");
  EXPECT_NEAR(std::stod(J[0]), pi * d * d * d * d / 32, 1e-4 * pi * d * d * d * d / 32) << r.out;
  EXPECT_NE(r.out.find("coefficients: numerical"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("circle, diameter d = 0.0725 m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wrote S.csv"), std::string::npos) << r.out;

  // Every sensor: FE g = R; the model's g is the FE g; the closed form is R as well. h against
  // Timoshenko & Goodier's flexure field of the circle (nu from E, G): on the surface at angle a,
  // tau . t = (1 + 2 nu) / ((1 + nu) pi R^2) (t . direction of V) per newton.
  const Table t = read_table(path("S.csv"));
  ASSERT_EQ(t.size(), 4u) << read_text(path("S.csv"));
  EXPECT_EQ(t[1][0], "sg1");
  EXPECT_EQ(t[2][0], "sg2");
  EXPECT_EQ(t[3][0], "fo1");
  EXPECT_EQ(t[3][1], "fbg");
  const double G = 26.9e9, nu = 71.7e9 / (2 * G) - 1, peak = (1 + 2 * nu) / ((1 + nu) * pi * R * R * G);
  for (std::size_t i = 1; i < t.size(); ++i) {
    EXPECT_NEAR(cell_value(t, i, "g_fe"), R, 1e-9 * R) << t[i][0];
    EXPECT_NEAR(cell_value(t, i, "g_model"), R, 1e-9 * R) << t[i][0];
    EXPECT_NEAR(cell_value(t, i, "g_closed_form"), R, 1e-12 * R) << t[i][0];
    const double t_eta = cell_value(t, i, "t_eta"), t_zeta = cell_value(t, i, "t_zeta");
    EXPECT_NEAR(cell_value(t, i, "h_eta"), peak * t_eta, 1e-2 * peak) << t[i][0];
    EXPECT_NEAR(cell_value(t, i, "h_zeta"), peak * t_zeta, 1e-2 * peak) << t[i][0];
    EXPECT_NEAR(cell_value(t, i, "eta_centroid"), cell_value(t, i, "eta"), 1e-12) << t[i][0];
  }
  EXPECT_NEAR(cell_value(t, 1, "zeta"), R, 1e-12);  // sg1 at 90 deg
}

TEST_F(Cli, SectionOfTheRectangleHasTheSaintVenantGAtTheMiddleOfTheLongSide) {
  const Result r = run_expect(fmt::format("section --config '{}' --csv S.csv", kPrinceton), 0);
  // Timoshenko & Goodier sec. 109: the largest shear stress, at the middle of the long side b,
  // is G phi' t k with k = 1 - 8/pi^2 sum_{n odd} 1 / (n^2 cosh(n pi b / (2 t))), t the short side.
  constexpr double b = 0.0127, th = 0.003175, pi = 3.14159265358979323846;
  double sum = 0;
  for (int n = 1; n < 200; n += 2) sum += 1.0 / (n * n * std::cosh(n * pi * b / (2 * th)));
  const double g = th * (1 - 8 / (pi * pi) * sum);
  const Table t = read_table(path("S.csv"));
  ASSERT_GE(t.size(), 2u);
  ASSERT_EQ(t[1][0], "sg1");  // side: top, offset 0
  EXPECT_NEAR(cell_value(t, 1, "eta"), 0.0, 1e-12);
  EXPECT_NEAR(cell_value(t, 1, "zeta"), th / 2, 1e-12);
  EXPECT_NEAR(cell_value(t, 1, "g_fe"), g, 5e-3 * g) << r.out;
  EXPECT_NEAR(cell_value(t, 1, "g_closed_form"), g, 1e-9 * g);
  // J: FE against the series of the closed form, and their printed ratio.
  const std::vector<std::string> J = property_row(r.out, "J");
  EXPECT_NEAR(std::stod(J[0]) / std::stod(J[1]), 1.0, 5e-3) << r.out;
  EXPECT_NEAR(std::stod(J[2]), std::stod(J[0]) / std::stod(J[1]), 1e-5) << r.out;
}

// The other section types of the config through `beamsense section`, each against a closed form
// it does not compute itself: a tube (J = pi (D^4 - d^4) / 32, g = R on the outer wall), a square
// given as polygon points (Saint-Venant series, Timoshenko & Goodier sec. 109), a thin-walled box
// (Bredt, O(t/H) off) and a NACA 0012 (the thin-section estimate, 2.25 % high in J: docs/config.md).
TEST_F(Cli, SectionOfTubeSquarePolygonBoxAndNacaAgainstTheirClosedForms) {
  const std::string circle = "section:\n  type: circle\n  diameter: 0.0725      # m\n";
  const std::string sensors =
      "  - {id: sg1, kind: rosette, angle_deg: 90}     # from +eta toward +zeta\n"
      "  - {id: sg2, kind: rosette, angle_deg: 210}\n"
      "  - {id: fo1, kind: fbg, angle_deg: 330}\n";
  const auto config = [&](const std::string& name, const std::string& section, const std::string& placed) {
    std::string text = edited_example(circle, section);
    if (!placed.empty()) {
      const std::size_t at = text.find(sensors);
      EXPECT_NE(at, std::string::npos);
      text.replace(at, sensors.size(), placed);
    }
    write_text(path(name + ".yaml"), text);
    const Result r = run_expect(fmt::format("section --config {}.yaml --csv {}.csv", name, name), 0);
    const Table t = read_table(path(name + ".csv"));
    EXPECT_EQ(t.size(), 4u) << name;  // header + 3 sensors
    return std::pair{r.out, t};
  };
  constexpr double pi = 3.14159265358979323846;
  {
    const double D = 0.0725, d = 0.06, J = pi * (std::pow(D, 4) - std::pow(d, 4)) / 32;
    const auto [out, t] = config("tube", "section:\n  type: hollow_circle\n  outer_diameter: 0.0725\n  inner_diameter: 0.06\n", "");
    EXPECT_NEAR(std::stod(property_row(out, "J")[0]), J, 1e-4 * J) << out;
    for (std::size_t i = 1; i < t.size(); ++i) EXPECT_NEAR(cell_value(t, i, "g_fe"), D / 2, 1e-6 * D) << t[i][0];
  }
  {
    // A square of side a: J = beta a^4 and g at the middle of a side = a k, both from the series.
    const double a = 0.02;
    double beta = 1.0 / 3, sum = 0;
    for (int n = 1; n < 200; n += 2) {
      beta -= 64 / (pi * pi * pi * pi * pi) * std::tanh(n * pi / 2) / (n * n * n * n * n);
      sum += 1.0 / (n * n * std::cosh(n * pi / 2));
    }
    const double J = beta * std::pow(a, 4), g = a * (1 - 8 / (pi * pi) * sum);
    const auto [out, t] = config("square",
                                 "section:\n  type: polygon\n  points: [[0.01, -0.01], [0.01, 0.01], [-0.01, 0.01], [-0.01, -0.01]]\n",
                                 "  - {id: sg1, kind: rosette, arc: 0.01}\n  - {id: sg2, kind: rosette, arc: 0.03}\n"
                                 "  - {id: fo1, kind: fbg, arc: 0.045}\n");
    EXPECT_NEAR(std::stod(property_row(out, "J")[0]), J, 5e-3 * J) << out;
    EXPECT_EQ(property_row(out, "J")[1], "-") << "a polygon has no closed form";
    EXPECT_NEAR(cell_value(t, 1, "g_fe"), g, 5e-3 * g);  // middle of the first side
    EXPECT_NEAR(cell_value(t, 2, "g_fe"), g, 5e-3 * g);  // middle of the second
  }
  {
    const double W = 0.1, H = 0.06, w = 0.002, Am = (W - w) * (H - w);
    const double bredt = 4 * Am * Am / (2 * (W - w) / w + 2 * (H - w) / w);
    const auto [out, t] = config("box", "section:\n  type: box\n  width: 0.1\n  height: 0.06\n  side_wall: 0.002\n  flange_wall: 0.002\n",
                                 "  - {id: sg1, kind: rosette, side: top}\n  - {id: sg2, kind: rosette, side: right}\n"
                                 "  - {id: fo1, kind: fbg, side: bottom, offset: 0.02}\n");
    EXPECT_NEAR(std::stod(property_row(out, "J")[0]), bredt, 0.02 * bredt) << out;
  }
  {
    const auto [out, t] = config("naca", "section:\n  type: naca\n  code: \"0012\"\n  chord: 0.1\n",
                                 "  - {id: sg1, kind: rosette, chord_fraction: 0.3, surface: upper}\n"
                                 "  - {id: sg2, kind: rosette, chord_fraction: 0.3, surface: lower}\n"
                                 "  - {id: fo1, kind: fbg, chord_fraction: 0.6, surface: upper}\n");
    const double ratio = std::stod(property_row(out, "J")[2]);
    EXPECT_GT(ratio, 0.96) << out;
    EXPECT_LT(ratio, 1.0) << out;
    EXPECT_NEAR(cell_value(t, 1, "g_fe"), cell_value(t, 2, "g_fe"), 1e-9) << "a symmetric airfoil";
  }
}

TEST_F(Cli, SectionWithClosedFormCoefficientsStillAnalysesAndPrintsTheRatio) {
  write_text(path("closed.yaml"), edited_example("  diameter: 0.0725", "  diameter: 0.0725\n  coefficients: closed_form"));
  const Result r = run_expect("section --config closed.yaml --csv S.csv", 0);
  EXPECT_NE(r.out.find("coefficients: closed_form"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("FE/closed"), std::string::npos) << r.out;
  constexpr double d = 0.0725, pi = 3.14159265358979323846, J_exact = pi * d * d * d * d / 32;
  const std::vector<std::string> J = property_row(r.out, "J");
  EXPECT_NEAR(std::stod(J[0]), J_exact, 1e-4 * J_exact) << r.out;
  EXPECT_NEAR(std::stod(J[1]), J_exact, 1e-5 * J_exact) << r.out;  // printed to 6 digits
  ASSERT_NE(J[2], "-") << r.out;
  EXPECT_NEAR(std::stod(J[2]), std::stod(J[0]) / std::stod(J[1]), 2e-6) << r.out;
  EXPECT_NEAR(std::stod(J[2]), 1.0, 1e-4) << r.out;
  // The model's g is the closed form's (R exactly).
  const Table t = read_table(path("S.csv"));
  for (std::size_t i = 1; i < t.size(); ++i) EXPECT_EQ(cell_value(t, i, "g_model"), d / 2) << t[i][0];
}

TEST_F(Cli, SectionWithoutMaterialSaysThatHNeedsGAndShowsAGivenG) {
  const std::string material = "material:               # aluminium 7075 (used by simulate)\n  E: 71.7e9             # Pa\n  G: 26.9e9             # Pa\n";
  std::string text = edited_example(material, "");
  const std::string sg1 = "{id: sg1, kind: rosette, angle_deg: 90}";
  ASSERT_NE(text.find(sg1), std::string::npos);
  text.replace(text.find(sg1), sg1.size(), "{id: sg1, kind: rosette, angle_deg: 90, g: 0.03}");
  write_text(path("bare.yaml"), text);
  const Result r = run_expect("section --config bare.yaml --csv S.csv", 0);
  EXPECT_NE(r.out.find("h needs the shear modulus G"), std::string::npos) << r.out;
  const std::vector<std::string> row = line_starting(r.out, "sg2");
  ASSERT_GE(row.size(), 11u) << r.out;
  EXPECT_EQ(row[9], "-") << r.out;
  EXPECT_EQ(row[10], "-") << r.out;
  const Table t = read_table(path("S.csv"));
  EXPECT_EQ(t.at(2).at(column(t, "h_eta")), "nan");
  EXPECT_NEAR(cell_value(t, 2, "g_fe"), 0.0725 / 2, 1e-9);
  // sg1's g is given in the config: the model uses it, the FE and closed-form columns are R.
  EXPECT_EQ(cell_value(t, 1, "g_model"), 0.03);
  EXPECT_NEAR(cell_value(t, 1, "g_fe"), 0.0725 / 2, 1e-9);
  EXPECT_NEAR(cell_value(t, 1, "g_closed_form"), 0.0725 / 2, 1e-12);
}

TEST_F(Cli, SectionFigureIsAPng) {
  const Result r = run_expect(fmt::format("section --config '{}' --figure F.png", kPrinceton), 0);
  if (!has_matplotlib()) {
    std::printf("[ SKIPPED  ] the figure's PNG: /usr/bin/python3 has no matplotlib or numpy (apt-get install "
                "python3-matplotlib python3-numpy)\n");
    EXPECT_NE(r.out.find("figure skipped:"), std::string::npos) << r.out;
    return;
  }
  EXPECT_NE(r.out.find("figure: F.png"), std::string::npos) << r.out << r.err;
  const std::string png = read_text(path("F.png"));
  ASSERT_GE(png.size(), 8u) << r.out << r.err;
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_GT(png.size(), 20000u);  // two panels with colour, not an empty canvas
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().filename(), "F.png") << e.path();
}

TEST_F(Cli, SectionFigureWithoutPythonIsSkippedNotFailed) {
  const Result r = run(fmt::format("section --config '{}' --figure F.png", kExample), "BEAMSENSE_PYTHON=/nonexistent/python3 ");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("figure skipped: /nonexistent/python3 not found"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(path("F.png")));
}

TEST_F(Cli, SectionErrorsNameTheConfigOrThePath) {
  Result r = run_expect("section --config absent.yaml", 2);
  EXPECT_NE(r.err.find("beamsense: error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("absent.yaml"), std::string::npos) << r.err;
  write_text(path("bad.yaml"), edited_example("  diameter: 0.0725", "  diameter: -1"));
  r = run_expect("section --config bad.yaml", 2);
  EXPECT_NE(r.err.find("beamsense: error: bad.yaml:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("diameter"), std::string::npos) << r.err;

  r = run_expect(fmt::format("section --config '{}' --csv nodir/S.csv", kExample), 2);
  EXPECT_NE(r.err.find("beamsense: error: nodir/S.csv"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");  // refused before anything is printed
  r = run_expect(fmt::format("section --config '{}' --figure nodir/F.png", kExample), 2);
  EXPECT_NE(r.err.find("beamsense: error: --figure nodir/F.png: the directory nodir does not exist"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.out, "");
  r = run_expect(fmt::format("section --config '{}' --figure F.svg", kExample), 2);
  EXPECT_NE(r.err.find("--figure F.svg: expected a file name ending in .png"), std::string::npos) << r.err;
  EXPECT_TRUE(temporaries().empty());
  r = run("section");
  EXPECT_GE(r.status, 100) << r.err;
  EXPECT_NE(r.err.find("--config"), std::string::npos) << r.err;
}

}  // namespace
