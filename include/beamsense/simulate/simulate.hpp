#pragma once
/// @file simulate.hpp
/// Layer simulate: forward models that make strain frames and truth shapes from loads.
/// The analytical generator of thesis sec. 2.3: tip forces F_y, F_z (along +Y, +Z) and
/// torque M_t (about +xi) on a uniform cantilever of the config's section and material.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "beamsense/core/enum_names.hpp"
#include "beamsense/core/geometry.hpp"
#include "beamsense/core/material.hpp"
#include "beamsense/core/sensors.hpp"
#include "beamsense/core/strain_model.hpp"

namespace beamsense {

struct TipLoad {
  double Fy = 0.0;  ///< [N] chordwise tip force
  double Fz = 0.0;  ///< [N] flapwise tip force
  double Mt = 0.0;  ///< [N m] tip torque about +xi
};

enum class BeamTheory { euler_bernoulli, timoshenko };
inline constexpr EnumNameTable<BeamTheory, 2> kBeamTheoryNames{
    {{BeamTheory::euler_bernoulli, "euler-bernoulli"}, {BeamTheory::timoshenko, "timoshenko"}}};

/// What the simulated sensors see.
enum class StrainModel {
  linear,     ///< eps = -v'' Y - w'' Z with the section rotated by theta only (the thesis's
              ///< analytical strains, eq. 2.25 corrected): what chapter 5's figures use
  nonlinear,  ///< full eq. 2.1 with b = theta + phi, the 2nd-order terms and u' = 0
};
inline constexpr EnumNameTable<StrainModel, 2> kStrainModelNames{
    {{StrainModel::linear, "linear"}, {StrainModel::nonlinear, "nonlinear"}}};

/// Truth of the analytical cantilever at one span position.
struct TruthPoint {
  double xi = 0.0, v = 0.0, w = 0.0, phi = 0.0;
};

/// Static tip-loaded uniform cantilever (linear elasticity, small displacements).
/// Bending moments are resolved in the section frame (rotated by the built-in twist, product
/// moment included) and integrated numerically along the span when theta varies; for an
/// untwisted symmetric section this is exactly eqs. 2.27-2.31.
class AnalyticalCantilever {
 public:
  /// @throws InputError for E <= 0, G <= 0 or a degenerate section
  AnalyticalCantilever(const Beam& beam, const Section& section, Material material, TipLoad load,
                       BeamTheory theory = BeamTheory::euler_bernoulli);
  /// Axis state at xi (curvatures, twist, slopes): what the strain model needs.
  AxisState state(double xi) const;
  /// Displacements and twist at xi.
  TruthPoint truth(double xi) const;
  /// Strains of every channel (canonical order) from `model`.
  void strains(const SensorLayout& layout, StrainModel model, Eigen::Ref<Eigen::VectorXd> out) const;

 private:
  Beam beam_;
  Material material_;
  TipLoad load_;
  BeamTheory theory_;
  SectionProperties props_;
  // Cumulative integrals on a fine grid (for twisted beams): slopes and displacements.
  std::vector<double> grid_, dv_, dw_, v_, w_, sv_, sw_;
};

/// Multiplicative noise of eq. 5.1: x <- x (1 + U(-amplitude, amplitude)), one draw per
/// channel, reproducible for a given seed on every platform (own uniform mapping).
class NoiseGenerator {
 public:
  explicit NoiseGenerator(std::uint64_t seed);
  void apply(double amplitude, Eigen::Ref<Eigen::VectorXd> channels);
  /// Additive Gaussian noise: x <- x + N(0, sigma^2) (a gauge's electrical noise floor;
  /// not in the thesis). @throws InputError for sigma < 0 or not finite
  void apply_additive(double sigma, Eigen::Ref<Eigen::VectorXd> channels);
  double uniform(double lo, double hi);
  double gaussian();  ///< standard normal (Box-Muller on two uniform draws)

 private:
  std::uint64_t state_;
};

}  // namespace beamsense
