// study faults (issue 10) against independent leave-one-out refits: models built without the
// sensor (their own pseudo-inverses and analytic uncertainty propagation), and the solve's own
// residuals for what a bias moves.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "beamsense/core/solve.hpp"
#include "beamsense/core/uncertainty.hpp"
#include "beamsense/simulate/simulate.hpp"
#include "beamsense/study/fault_study.hpp"

using namespace beamsense;

namespace {

Config five_sensors(int modes) {
  Config c = load_config(BEAMSENSE_SOURCE_DIR "/examples/circular-beam-5-sensors.yaml");
  c.chordwise.count = c.flapwise.count = c.torsion.count = modes;
  c.torsion.static_shapes = 0;  // n modes everywhere (the example has a static torsion shape)
  return c;
}

Model model_of(const Config& c) { return build_model(c.beam, c.layout, make_modes(c), c.options); }

int index_of(const FaultStudy& s, const std::string& name) {
  return static_cast<int>(std::find(s.names.begin(), s.names.end(), name) - s.names.begin());
}

const StudyCase kCase{thesis_loads::large_2};

}  // namespace

TEST(FaultStudy, ErrorGrowthOfAFibreLostEqualsAModelBuiltWithoutIt) {
  const Config config = five_sensors(3);
  const Model model = model_of(config);
  FaultOptions options;
  options.sigma_axial = 3e-6;
  options.sigma_shear = 5e-6;
  const FaultStudy study = study_faults(config, model, options, kCase, false);
  ASSERT_EQ(study.single.size(), static_cast<std::size_t>(model.n_channels));
  const AnalyticalCantilever beam(config.beam, *config.section, *config.material, kCase.load);

  Eigen::VectorXd strains(model.n_channels);
  beam.strains(model.layout, StrainModel::linear, strains);
  Eigen::VectorXd sigma(model.n_channels);
  const auto channels = model.layout.channels();
  for (int c = 0; c < model.n_channels; ++c) sigma[c] = channels[static_cast<std::size_t>(c)].shear ? 5e-6 : 3e-6;
  const PredictedUncertainty all = predict_uncertainty(model, strains, sigma);

  for (int station : {1, 3, 5}) {
    for (const char* fibre : {"fo1", "fo2"}) {
      SensorLayout reduced = config.layout;
      auto& sensors = reduced.stations[static_cast<std::size_t>(station - 1)].sensors;
      sensors.erase(std::find_if(sensors.begin(), sensors.end(), [&](const Sensor& s) { return s.id == fibre; }));
      const Model without = build_model(config.beam, reduced, make_modes(config), config.options);
      Eigen::VectorXd y(without.n_channels), s(without.n_channels);
      beam.strains(without.layout, StrainModel::linear, y);
      const auto ch = without.layout.channels();
      for (int c = 0; c < without.n_channels; ++c) s[c] = ch[static_cast<std::size_t>(c)].shear ? 5e-6 : 3e-6;
      const PredictedUncertainty u = predict_uncertainty(without, y, s);
      double expected = 1.0;
      for (const auto& [lost, full] : {std::pair{&u.std_v, &all.std_v}, {&u.std_w, &all.std_w}, {&u.std_phi, &all.std_phi}})
        for (Eigen::Index p = 0; p < full->size(); ++p)
          if ((*full)[p] > 1e-9 * full->maxCoeff()) expected = std::max(expected, (*lost)[p] / (*full)[p]);
      const std::string name = "s" + std::to_string(station) + "_" + fibre + "_axial";
      const FaultStudyRow& row = study.single[static_cast<std::size_t>(index_of(study, name))];
      EXPECT_NEAR(row.error_growth, expected, 1e-4 * expected) << name;
      EXPECT_GT(row.error_growth, 1.0) << name;
      EXPECT_EQ(row.dropped_modes, 0);
    }
  }
}

TEST(FaultStudy, DetectableExactlyWhereABiasMovesTheSolvesResiduals) {
  for (int modes : {3, 5}) {
    const Config config = five_sensors(modes);
    const Model model = model_of(config);
    const FaultStudy study = study_faults(config, model, FaultOptions{}, kCase, false);
    const AnalyticalCantilever beam(config.beam, *config.section, *config.material, kCase.load);
    Eigen::VectorXd y(model.n_channels);
    beam.strains(model.layout, StrainModel::linear, y);
    Workspace ws(model);
    solve(model, ws, y);
    const Eigen::VectorXd base = ws.residual;
    for (int c = 0; c < model.n_channels; ++c) {
      Eigen::VectorXd b = y;
      b[c] += 1e-5;  // five sigma of the default noise
      solve(model, ws, b);
      // Moves the residuals by more than 1e-3 of the bias: what "detectable" must mean.
      const bool moves = (ws.residual - base).norm() > 1e-3 * 1e-5;
      EXPECT_EQ(study.single[static_cast<std::size_t>(c)].detectable, moves) << study.names[static_cast<std::size_t>(c)];
    }
  }
}

TEST(FaultStudy, TheThesisLayoutHasNoRedundancyAtItsStationsAndSaysWhatToAdd) {
  const Config config = load_config(BEAMSENSE_SOURCE_DIR "/examples/circular-beam.yaml");
  const Model model = model_of(config);
  const FaultStudy study = study_faults(config, model, FaultOptions{}, kCase, true);
  const auto channels = model.layout.channels();
  int stations_named = 0;
  for (const std::string& line : study.advice)
    stations_named += line.rfind("station ", 0) == 0 && line.find("Add an axial sensor") != std::string::npos;
  EXPECT_EQ(stations_named, model.n_stations);
  for (int c = 0; c < model.n_channels; ++c)
    if (!channels[static_cast<std::size_t>(c)].shear) EXPECT_FALSE(study.single[static_cast<std::size_t>(c)].detectable);
  const auto n = static_cast<std::size_t>(model.n_channels);
  EXPECT_EQ(study.pairs.size(), n * (n - 1) / 2);
  // Losing an axial reading on the thesis layout leaves its station out: the bending fit then
  // has 4 stations for 5 modes and keeps 4.
  const FaultStudyRow& row = study.single[1 - 1];  // s1_sg1_axial
  EXPECT_EQ(row.dropped_modes, 2) << row.note;
  const Table t = to_table(study);
  EXPECT_EQ(t.rows.size(), n + n * (n - 1) / 2);
}
