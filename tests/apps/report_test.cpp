// `beamsense report` on the shipped examples: its table's numbers against the core computed
// here directly (build_model / solve / AnalyticalCantilever), and a self-contained HTML page.
#include <cmath>
#include <filesystem>
#include <regex>

#include <gtest/gtest.h>

#include "study_helpers.hpp"

using namespace beamsense;
using namespace beamsense::testing;
namespace fs = std::filesystem;

namespace {

/// The `ours` value of the table row with this figure whose quantity contains `what`.
double ours(const CsvTable& t, const std::string& figure, const std::string& what = "") {
  for (std::size_t i = 0; i < t.rows.size(); ++i)
    if (t.text(i, "figure") == figure && t.text(i, "quantity").find(what) != std::string::npos) return t.num(i, "ours");
  ADD_FAILURE() << "no row for figure " << figure << " / " << what;
  return std::nan("");
}

// The report reproduces chapter 5 with the thesis's shear-gauge model (with_thesis_model).
CoreRun thesis_run(const SensorLayout& layout, int modes, TipLoad load, bool allow = false,
                   BeamTheory theory = BeamTheory::euler_bernoulli) {
  return core_run(without_transverse_shear(layout), modes, load, allow, theory, {kL}, ShearModel::torsion_only);
}

double pooled_rms_w(const SensorLayout& layout, int seeds) {
  const CoreRun clean = thesis_run(layout, 5, kLarge2);
  const AnalyticalCantilever truth(Beam{kL, {}}, example_circle(), kAl7075, kLarge2);
  Eigen::VectorXd c0(clean.model.n_channels), ch(clean.model.n_channels);
  truth.strains(clean.model.layout, StrainModel::linear, c0);
  Workspace ws(clean.model);
  double sum = 0.0;
  for (int seed = 1; seed <= seeds; ++seed) {
    NoiseGenerator noise(static_cast<std::uint64_t>(seed));
    ch = c0;
    noise.apply(0.05, ch);
    solve(clean.model, ws, ch);
    for (int s = 0; s < 5; ++s) sum += std::pow((ws.shape.w[s] - clean.truth[s].w) / clean.truth[s].w, 2);
  }
  return std::sqrt(sum / (5.0 * seeds));
}

}  // namespace

TEST(Report, TableMatchesTheCoreOnTheShippedExamples) {
  const fs::path dir = test_dir();
  const CliResult r = run_cli(dir, "report --out rep");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const CsvTable t = read_csv_table(dir / "rep" / "table.csv");
  ASSERT_GE(t.rows.size(), 20u);
  EXPECT_EQ(t.header, (std::vector<std::string>{"figure", "scenario", "quantity", "thesis", "ours", "unit", "note"}));
  for (std::size_t i = 0; i < t.rows.size(); ++i) EXPECT_FALSE(t.text(i, "thesis").empty()) << i;

  auto near = [](double a, double b) { EXPECT_NEAR(a, b, 1e-9 * std::abs(b) + 1e-12); };
  const CoreRun s1 = thesis_run(three_sensors(), 5, kSmall1);
  near(ours(t, "5.5"), 100 * s1.max_err(0));
  near(ours(t, "5.6"), 100 * s1.max_err(1));
  EXPECT_NEAR(ours(t, "5.5"), 0.0173, 0.0005);  // thesis: 0.017-0.018 %
  const CoreRun tim = thesis_run(three_sensors(), 5, kSmall1, false, BeamTheory::timoshenko);
  near(ours(t, "5.13a"), 100 * tim.err(0, 0));
  EXPECT_GT(ours(t, "5.13a"), 2.0);  // thesis: exceeds 2 %
  const CoreRun l2 = thesis_run(three_sensors(), 5, kLarge2);
  near(ours(t, "5.23a"), 100 * l2.max_err(0));
  near(ours(t, "5.24a"), 100 * l2.max_err(1));
  EXPECT_LE(ours(t, "5.24a"), 2.5);  // thesis: not exceeding 2.5 %
  const CoreRun one = thesis_run(three_sensors(), 1, kSmall2);
  near(ours(t, "5.37", "flapwise"), 100 * one.max_err(1));
  near(ours(t, "5.37", "twist"), 100 * one.max_err(2));
  const CoreRun six = thesis_run(three_sensors(), 6, kSmall2, /*allow=*/true);
  near(ours(t, "5.42", "flapwise"), 100 * six.max_err(1));
  near(ours(t, "5.42", "twist"), 100 * six.max_err(2));
  // Four stations (station 3 removed): the best number of modes, from the core.
  const std::vector<double> four{0.045, 0.090, 0.270, 0.540};
  int best = 1;
  double best_err = 1e300;
  for (int n = 1; n <= 5; ++n) {
    const double e = thesis_run(three_sensors(four), n, kSmall2, true).max_err(1);
    if (e < best_err) best_err = e, best = n;
  }
  EXPECT_EQ(ours(t, "5.46"), best);
  // 3 vs 5 sensors under eq. 5.1 noise, 200 seeds (the report's default).
  near(ours(t, "5.50"), pooled_rms_w(five_sensors(), 200) / pooled_rms_w(three_sensors(), 200));
  for (const char* fig : {"5.49", "5.50", "5.51"}) EXPECT_LT(ours(t, fig), 1.0) << fig;
  EXPECT_LT(ours(t, "5.33a"), 1e-6);  // twist alone is linear
  EXPECT_LT(ours(t, "-", "predicted vs Monte Carlo"), 10.0);

  // The page: the table and every figure it names, beside it.
  const std::string html = slurp(dir / "rep" / "index.html");
  EXPECT_NE(html.find("<table>"), std::string::npos);
  EXPECT_NE(html.find("0.017-0.018 %"), std::string::npos);
  const std::regex img("<img src=\"([^\"]+)\"");
  int images = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), img); it != std::sregex_iterator(); ++it, ++images)
    EXPECT_TRUE(fs::exists(dir / "rep" / (*it)[1].str())) << (*it)[1].str();
  if (r.out.find("figures skipped") == std::string::npos) EXPECT_GE(images, 15);
  fs::remove_all(dir);
}

TEST(Report, WithoutPythonThePageSaysWhyFiguresAreMissing) {
  const fs::path dir = test_dir();
  const CliResult r = run_cli(dir, "report --out rep --seeds 10 --noise-seeds 10", "BEAMSENSE_PYTHON=/nonexistent/py ");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("figures skipped: /nonexistent/py not found"), std::string::npos) << r.out;
  const std::string html = slurp(dir / "rep" / "index.html");
  EXPECT_NE(html.find("Figures skipped: /nonexistent/py not found"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "rep" / "table.csv"));
  const CliResult bad = run_cli(dir, "report --out rep --config /nonexistent.yaml");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("/nonexistent.yaml"), std::string::npos) << bad.err;
  fs::remove_all(dir);
}
