#include "beamsense/study/fault_study.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "beamsense/core/exclusion.hpp"
#include "beamsense/core/uncertainty.hpp"
#include "beamsense/simulate/simulation.hpp"

namespace beamsense {

namespace {

constexpr double kParallel = 0.99;  // |cos| of two whitened signatures beyond which they are not isolable

/// Predicted std of v, w, phi at every point (3 P values) with `plan`'s channels lost.
Eigen::VectorXd shape_std(const Model& m, const Eigen::VectorXd& strains, const Eigen::VectorXd& sigma,
                          const ExclusionPlan* plan) {
  const ShapeJacobian J = numerical_shape_jacobian(m, strains, 1e-6, plan);
  const int P = m.n_points();
  Eigen::MatrixXd A(3 * P, m.n_channels);
  A << J.v, J.w, J.phi;
  return (A * sigma.asDiagonal()).rowwise().norm();
}

double growth(const Eigen::VectorXd& lost, const Eigen::VectorXd& all) {
  double g = 1.0;
  const double floor = 1e-9 * std::max(all.maxCoeff(), 1e-300);
  for (Eigen::Index i = 0; i < all.size(); ++i)
    if (all[i] > floor) g = std::max(g, lost[i] / all[i]);
  return g;
}

/// Detectable and isolable flags of every channel on one plan's parity.
void judge(const ParityMatrices& p, const Eigen::VectorXd& sigma, int j, const std::vector<int>& excluded,
           bool& detectable, bool& isolable) {
  detectable = p.c[j] * sigma[j] * sigma[j] > 1e-6;
  isolable = detectable;
  if (!detectable) return;
  for (Eigen::Index i = 0; i < p.c.size() && isolable; ++i) {
    if (i == j || std::binary_search(excluded.begin(), excluded.end(), static_cast<int>(i))) continue;
    if (!(p.c[i] * sigma[i] * sigma[i] > 1e-6)) continue;
    const double cosine = p.Q(i, j) / std::sqrt(p.c[i] * p.c[j]);
    if (std::abs(cosine) >= kParallel) isolable = false;
  }
}

/// Noise-free error of the solve with `plan` at the load, relative to the span maximum.
double load_error(const Model& m, const Eigen::VectorXd& strains, const std::vector<TruthPoint>& truth,
                  const ExclusionPlan* plan) {
  Workspace ws(m);
  solve(m, ws, strains, 0.0, plan);
  double worst = 0.0;
  auto quantity = [&](const Eigen::VectorXd& x, auto ref) {
    double span = 0.0;
    for (const TruthPoint& t : truth) span = std::max(span, std::abs(ref(t)));
    if (span == 0.0) return;
    for (std::size_t p = 0; p < truth.size(); ++p)
      worst = std::max(worst, std::abs(x[static_cast<Eigen::Index>(p)] - ref(truth[p])) / span);
  };
  quantity(ws.shape.v, [](const TruthPoint& t) { return t.v; });
  quantity(ws.shape.w, [](const TruthPoint& t) { return t.w; });
  quantity(ws.shape.phi, [](const TruthPoint& t) { return t.phi; });
  return worst;
}

}  // namespace

FaultStudy study_faults(const Config& config, const Model& m, const FaultOptions& options, const StudyCase& sc,
                        bool pairs) {
  const Eigen::VectorXd sigma = channel_noise_sigma(m, options);
  const AnalyticalCantilever cantilever(config.beam, *config.section, require_material(config, "study faults"),
                                        sc.load, sc.theory);
  Eigen::VectorXd strains(m.n_channels);
  cantilever.strains(m.layout, sc.strain_model, strains);

  std::vector<TruthPoint> truth;
  for (double x : m.points) truth.push_back(cantilever.truth(x));

  FaultStudy study;
  study.names = m.layout.channel_names();
  study.load_error = load_error(m, strains, truth, nullptr);
  const ParityMatrices all = parity_matrices(m, nullptr, sigma);
  study.degrees_of_freedom = all.rank;
  const Eigen::VectorXd std_all = shape_std(m, strains, sigma, nullptr);

  std::vector<ParityMatrices> single_parity;
  for (int j = 0; j < m.n_channels; ++j) {
    FaultStudyRow row;
    row.lost = {j};
    judge(all, sigma, j, {}, row.detectable, row.isolable);
    const ExclusionPlan plan = make_exclusion_plan(m, {j});
    row.dropped_modes = plan.dropped_modes(m.n_torsion, m.n_chordwise, m.n_flapwise);
    row.error_growth = growth(shape_std(m, strains, sigma, &plan), std_all);
    row.load_error = load_error(m, strains, truth, &plan);
    row.note = plan.note;
    study.single.push_back(std::move(row));
    if (pairs) single_parity.push_back(parity_matrices(m, &plan, sigma));
  }
  if (pairs) {
    for (int i = 0; i < m.n_channels; ++i)
      for (int j = i + 1; j < m.n_channels; ++j) {
        FaultStudyRow row;
        row.lost = {i, j};
        bool det_j = false, iso_j = false;
        judge(single_parity[static_cast<std::size_t>(i)], sigma, j, {i}, det_j, iso_j);
        row.detectable = study.single[static_cast<std::size_t>(i)].detectable && det_j;
        row.isolable = study.single[static_cast<std::size_t>(i)].isolable && iso_j;
        const ExclusionPlan plan = make_exclusion_plan(m, {i, j});
        row.dropped_modes = plan.dropped_modes(m.n_torsion, m.n_chordwise, m.n_flapwise);
        row.error_growth = growth(shape_std(m, strains, sigma, &plan), std_all);
        row.load_error = load_error(m, strains, truth, &plan);
        row.note = plan.note;
        study.pairs.push_back(std::move(row));
      }
  }

  // ---- advice: where there is no redundancy, from the layout's counts ----------------------
  const std::vector<Channel> channels = m.layout.channels();
  const int S = m.n_stations;
  const int bending = std::max(m.n_chordwise, m.n_flapwise);
  for (int s = 0; s < S; ++s) {
    bool none = true;
    int axial = 0;
    for (int j = 0; j < m.n_channels; ++j) {
      const Channel& ch = channels[static_cast<std::size_t>(j)];
      if (ch.station != s || ch.shear) continue;
      ++axial;
      none = none && !study.single[static_cast<std::size_t>(j)].detectable;
    }
    if (axial > 0 && none)
      study.advice.push_back(fmt::format(
          "station {} (xi = {} m): its {} axial readings are not redundant ({} unknowns at the station: the common "
          "strain and two curvatures{}): no fault of them can be detected. Add an axial sensor (an FBG) at this "
          "station{}",
          s + 1, m.layout.stations[static_cast<std::size_t>(s)].xi, axial, 3,
          bending >= S ? fmt::format(", and the bending fit has {} modes on {} stations", bending, S) : "",
          bending >= S ? ", or use fewer bending modes than stations" : ""));
  }
  int shear = 0;
  bool shear_detectable = false;
  for (int j = 0; j < m.n_channels; ++j)
    if (channels[static_cast<std::size_t>(j)].shear) {
      ++shear;
      shear_detectable = shear_detectable || study.single[static_cast<std::size_t>(j)].detectable;
    }
  if (shear > 0 && m.n_torsion > 0 && !shear_detectable)
    study.advice.push_back(fmt::format(
        "torsion: {} shear readings for {} torsion modes leave no redundancy: add a rosette at a station (two "
        "rosettes at one station check each other) or use fewer torsion modes than shear stations",
        shear, m.n_torsion));
  int undetectable = 0, unisolable = 0;
  for (const FaultStudyRow& r : study.single) {
    undetectable += !r.detectable;
    unisolable += r.detectable && !r.isolable;
  }
  if (undetectable == 0 && unisolable == 0)
    study.advice.push_back("every single channel fault is detectable and isolable");
  else if (unisolable > 0)
    study.advice.push_back(fmt::format(
        "{} channel(s) are detectable but not isolable: another channel's fault moves the residuals the same way "
        "(|cos| >= {}); a fault there is reported as detected, and the channel is not left out", unisolable,
        kParallel));
  return study;
}

Table to_table(const FaultStudy& study) {
  Table t;
  t.columns = {"lost", "detectable", "isolable", "dropped_modes", "error_growth", "load_error [%]", "note"};
  t.key_columns = 1;
  auto name = [&](const std::vector<int>& lost) {
    std::string s;
    for (int c : lost) s += (s.empty() ? "" : "+") + study.names[static_cast<std::size_t>(c)];
    return s;
  };
  for (const auto* rows : {&study.single, &study.pairs})
    for (const FaultStudyRow& r : *rows)
      t.rows.push_back({name(r.lost), std::string(r.detectable ? "yes" : "no"), std::string(r.isolable ? "yes" : "no"),
                        static_cast<double>(r.dropped_modes), r.error_growth, 100.0 * r.load_error, r.note});
  return t;
}

}  // namespace beamsense
