#pragma once
// Test helpers of the study, uncertainty and report tests: the thesis's circular beam built
// directly from the core types (independently of the config and of study.cpp), a CSV reader
// for the tables the commands write, and a runner for the CLI.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <gtest/gtest.h>

#include "beamsense/core/geometry.hpp"
#include "beamsense/section/section_analysis.hpp"
#include "beamsense/core/model.hpp"
#include "beamsense/core/modes.hpp"
#include "beamsense/simulate/simulate.hpp"
#include "beamsense/core/solve.hpp"

namespace beamsense::testing {

inline constexpr double kL = 0.91, kD = 0.0725;
inline const Material kAl7075{71.7e9, 26.9e9};
inline const std::vector<double> kStations{0.045, 0.090, 0.135, 0.270, 0.540};
inline const std::string kThree = std::string(BEAMSENSE_SOURCE_DIR) + "/examples/circular-beam.yaml";
inline const std::string kFive = std::string(BEAMSENSE_SOURCE_DIR) + "/examples/circular-beam-5-sensors.yaml";

/// The examples' circle as their config makes it: coefficients from the section analysis
/// (J within 1e-6 of pi d^4/32, g = R to round-off; docs/section.md).
inline const Section& example_circle() {
  static const AnalysedSection circle(std::make_shared<const CircleSection>(kD),
                                      SectionAnalysisOptions{kAl7075.poisson_ratio(), {}});
  return circle;
}

/// E I of the examples' circle (pi d^4 / 64 about both axes): the transverse-shear model's data.
inline BendingStiffness example_bending_stiffness() {
  const double EI = kAl7075.E * M_PI * std::pow(kD, 4) / 64.0;
  return {EI, EI, 0.0};
}

/// Sensors at angles [deg] (rosette or fibre) at every station, ids as in the examples, with the
/// analysis's g and h (as the examples' config gives them).
inline SensorLayout circle_layout(const std::vector<std::pair<double, bool>>& sensors,
                                  const std::vector<double>& stations = kStations) {
  const CircleSection circle(kD);
  SensorLayout layout;
  const char* ids[] = {"sg1", "sg2", "fo1", "sg3", "fo2"};
  for (double x : stations) {
    Station st;
    st.xi = x;
    for (std::size_t i = 0; i < sensors.size(); ++i)
    {
      SectionPoint p = circle.at_angle(sensors[i].first * M_PI / 180.0);
      const auto [h_eta, h_zeta] = example_circle().shear_force_coefficients(p.eta, p.zeta, p.t_eta, p.t_zeta, kAl7075.G);
      p.h_eta = h_eta;
      p.h_zeta = h_zeta;
      st.sensors.push_back({ids[i], sensors[i].second ? SensorKind::rosette : SensorKind::fbg, p});
    }
    layout.stations.push_back(st);
  }
  return layout;
}
/// The thesis's model of the shear gauges: h = 0 (gamma = g phi' in the strains too).
inline SensorLayout without_transverse_shear(SensorLayout layout) {
  for (Station& st : layout.stations)
    for (Sensor& s : st.sensors) s.point.h_eta = s.point.h_zeta = 0.0;
  return layout;
}
inline SensorLayout three_sensors(const std::vector<double>& stations = kStations) {
  return circle_layout({{90, true}, {210, true}, {330, false}}, stations);
}
inline SensorLayout five_sensors() {
  return circle_layout({{90, true}, {210, true}, {330, false}, {270, true}, {150, false}});
}

/// n cantilever modes in every direction; in torsion after `torsion_static` static tip-torque
/// shapes (the examples' torsion set is torsion_static = 1 before 2 modes).
inline ModeSets analytic_modes(int n, int torsion_static = 0) {
  std::shared_ptr<const ModeSet> torsion = std::make_shared<CantileverTorsionModes>(kL, n);
  if (torsion_static > 0)
    torsion = std::make_shared<ConcatenatedModes>(std::vector<std::shared_ptr<const ModeSet>>{
        std::make_shared<CantileverStaticShapes>(kL, torsion_static, CantileverStaticShapes::Kind::torsion), torsion});
  return {std::make_shared<CantileverBendingModes>(kL, n), std::make_shared<CantileverBendingModes>(kL, n), torsion};
}

/// The core's answer: model points, reconstructed and reference shape.
struct CoreRun {
  Model model;
  Eigen::VectorXd v, w, phi;
  std::vector<TruthPoint> truth;
  double err(int q, int p) const {  // relative error, q: 0 v, 1 w, 2 phi
    const double x = q == 0 ? v[p] : q == 1 ? w[p] : phi[p];
    const TruthPoint& t = truth[static_cast<std::size_t>(p)];
    const double ref = q == 0 ? t.v : q == 1 ? t.w : t.phi;
    return std::abs(x - ref) / std::abs(ref);
  }
  double max_err(int q) const {
    double m = 0;
    for (int s = 0; s < model.n_stations; ++s) m = std::max(m, err(q, s));
    return m;
  }
};

inline CoreRun core_run(const SensorLayout& layout, int modes, TipLoad load, bool allow = false,
                        BeamTheory theory = BeamTheory::euler_bernoulli, std::vector<double> points = {kL},
                        ShearModel shear = ShearModel::transverse_shear, int torsion_static = 0) {
  const Beam beam{kL, {}, example_bending_stiffness()};
  const AnalyticalCantilever truth(beam, example_circle(), kAl7075, load, theory);
  ModelOptions opt;
  opt.kinematics = Kinematics::small_slope;  // as examples/circular-beam.yaml, which the studies read
  opt.allow_underdetermined = allow;
  opt.output_points = points;
  opt.shear_model = shear;
  CoreRun r{build_model(beam, layout, analytic_modes(modes, torsion_static), opt), {}, {}, {}, {}};
  Eigen::VectorXd ch(r.model.n_channels);
  truth.strains(r.model.layout, StrainModel::linear, ch);
  Workspace ws(r.model);
  EXPECT_TRUE(solve(r.model, ws, ch).ok());
  r.v = ws.shape.v;
  r.w = ws.shape.w;
  r.phi = ws.shape.phi;
  for (double x : r.model.points) r.truth.push_back(truth.truth(x));
  return r;
}

/// A config with 5 analytic torsion modes and no static shape in place of the examples' torsion
/// set: the studies' machinery is checked against core_run's n-modes-everywhere mirror with it.
template <class ConfigT>
ConfigT with_five_torsion_modes(ConfigT config) {
  config.torsion.count = 5;
  config.torsion.static_shapes = 0;
  return config;
}

inline const TipLoad kSmall1{-10000, -15000, 0}, kSmall2{-10000, -10000, 1000}, kLarge2{150000, 150000, -10000};

// ---- CSV tables ---------------------------------------------------------------------------

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
  /// NaN for an empty field.
  double num(std::size_t row, const std::string& name) const {
    const std::string& s = rows[row][static_cast<std::size_t>(col(name))];
    return s.empty() ? std::nan("") : std::stod(s);
  }
  const std::string& text(std::size_t row, const std::string& name) const {
    return rows[row][static_cast<std::size_t>(col(name))];
  }
};

/// RFC 4180 fields: quoted fields may hold commas and doubled quotes.
inline std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

inline CsvTable read_csv_table(const std::filesystem::path& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  CsvTable t;
  std::string line;
  if (std::getline(in, line)) t.header = split_csv_line(line);
  while (std::getline(in, line)) {
    t.rows.push_back(split_csv_line(line));
    EXPECT_EQ(t.rows.back().size(), t.header.size()) << path << ": " << line;
  }
  return t;
}

// ---- CLI ---------------------------------------------------------------------------------

struct CliResult {
  int status = -1;
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs `beamsense <args>` in `dir`; `env` is prepended (e.g. "BEAMSENSE_PYTHON=/x ").
inline CliResult run_cli(const std::filesystem::path& dir, const std::string& args, const std::string& env = "") {
  const std::filesystem::path out = dir / "cli.stdout", err = dir / "cli.stderr";
  const std::string command = fmt::format("cd '{}' && {}'{}' {} >'{}' 2>'{}'", dir.string(), env, BEAMSENSE_CLI, args,
                                          out.string(), err.string());
  const int raw = std::system(command.c_str());
  CliResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

/// A fresh directory under the temp dir, named after the running test.
inline std::filesystem::path test_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir = std::filesystem::temp_directory_path() /
                   fmt::format("beamsense_{}_{}_{}", info->test_suite_name(), info->name(), ::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace beamsense::testing
