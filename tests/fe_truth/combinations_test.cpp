// The FE-modes configuration of the `fe` tables (combinations.hpp), without running CalculiX.
#include "beamsense/fe_truth/combinations.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "beamsense/core/error.hpp"

using namespace beamsense;

namespace {

const std::string kConfig = R"(beam: {length: 2.0}
section: {type: rectangle, width: 0.1, thickness: 0.02}
material: {E: 70.0e9, G: 26.3e9}
stations: [0.2, 0.6, 1.0, 1.4, 1.8]
sensors:
  - {id: sg1, kind: rosette, side: top}
  - {id: sg2, kind: rosette, side: right}
  - {id: fo1, kind: fbg, side: bottom, offset: 0.02}
modes:
  chordwise: {source: analytic, count: 2}
  flapwise: {source: analytic, count: 3}
  torsion: {source: analytic, count: 1, static: 1, root: restrained}
)";

ExtractedModes modes_of(int chordwise, int flapwise, int torsion) {
  ExtractedModes m;
  for (const auto& [direction, n] : {std::pair{ModeDirection::chordwise, chordwise},
                                     std::pair{ModeDirection::flapwise, flapwise},
                                     std::pair{ModeDirection::torsion, torsion}})
    for (int i = 0; i < n; ++i) {
      ExtractedMode e;
      e.direction = direction;
      m.modes.push_back(e);
    }
  return m;
}

}  // namespace

// Every direction reads the modes file with the config's counts and static shapes, and the
// torsion root is free: the FE's modes hold the clamp's warping themselves.
TEST(Combinations, FeModesConfigReadsTheFileAndLeavesTheRootFree) {
  const Config config = parse_config(kConfig, "c.yaml");
  ASSERT_TRUE(config.torsion.restrained_root);
  const std::filesystem::path file = "fe-modes.yaml";
  const Config f = config_with_fe_modes(config, modes_of(2, 4, 1), 40, file);
  for (const ModeSource* s : {&f.chordwise, &f.flapwise, &f.torsion}) {
    EXPECT_EQ(s->kind, ModeSource::Kind::file);
    EXPECT_EQ(s->path, std::filesystem::absolute(file));
  }
  EXPECT_EQ(f.flapwise.count, 3);
  EXPECT_EQ(f.torsion.count, 1);
  EXPECT_EQ(f.torsion.static_shapes, 1);
  EXPECT_FALSE(f.torsion.restrained_root);
  EXPECT_TRUE(config.torsion.restrained_root) << "the config itself is left as it was";
}

TEST(Combinations, TooFewFeModesOfADirectionAreRefusedNamingIt) {
  const Config config = parse_config(kConfig, "c.yaml");
  try {
    config_with_fe_modes(config, modes_of(2, 2, 1), 40, "m.yaml");
    FAIL() << "accepted 2 flapwise modes for 3";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the modal analysis of 40 modes gave 2 flapwise modes, the config asks for 3"),
              std::string::npos)
        << e.what();
  }
}
