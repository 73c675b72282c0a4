#pragma once
/// @file rotating_beam.hpp
/// Finite-element modal solver of a cantilevered rotating blade (in the spirit of NREL's
/// BModes): coupled flap-lag-torsion about the undeformed, untensioned-in-shape blade, with
/// centrifugal stiffening (tension from the mass outboard, hub radius), the in-plane
/// centrifugal softening (-m Omega^2 v), pretwist, precone and the torsional propeller
/// moment. Method, equations and their sources: docs/rotor.md.
///
/// Frames and signs (CONVENTIONS.md): xi along the elastic axis from the root (clamped,
/// at hub_radius from the rotation axis) to the tip; v chordwise toward the leading edge
/// (lag, positive = lead), w flapwise (up), phi elastic twist about +xi (nose-up). The
/// section frame (eta, zeta) is the (Y, Z) frame rotated by the built-in twist theta.
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "beamsense/core/modes.hpp"

namespace beamsense {

/// One row of a span-wise property table. Values between rows are interpolated linearly.
struct BladeSection {
  double xi = 0.0;         ///< span position [m], from the root
  double ei_flap = 0.0;    ///< bending stiffness for bending along zeta (flapwise) [N m^2]
  double ei_lag = 0.0;     ///< bending stiffness for bending along eta (chordwise) [N m^2]
  double gj = 0.0;         ///< torsional stiffness [N m^2]
  double mass = 0.0;       ///< mass per length [kg/m]
  double i_flap = 0.0;     ///< int rho zeta^2 dA about the elastic axis [kg m] (thickness-wise)
  double i_lag = 0.0;      ///< int rho eta^2 dA about the elastic axis [kg m] (chord-wise)
  double twist = 0.0;      ///< built-in twist theta about +xi [rad]
  double cg_offset = 0.0;  ///< centre of mass ahead of the elastic axis, along +eta [m]
};

/// Structural description of one blade: length and a property table.
struct BladeProperties {
  double length = 0.0;                ///< blade length from root to tip [m]
  std::vector<BladeSection> sections;  ///< >= 2 rows, xi strictly increasing, first 0, last length
  /// A uniform blade: `s` (its xi ignored) from 0 to `length`, with a linear twist from
  /// `root_twist` to `tip_twist`.
  static BladeProperties uniform(double length, const BladeSection& s, double root_twist = 0.0,
                                 double tip_twist = 0.0);
};

/// Rotor operating point and mounting of the blade.
struct RotorState {
  double omega = 0.0;       ///< rotor speed Omega [rad/s], >= 0
  double hub_radius = 0.0;  ///< rotation axis to blade root [m], >= 0
  double precone = 0.0;     ///< precone angle beta_p [rad], |beta_p| < pi/2
};

/// Direction a mode is classified in, from its kinetic-energy share.
enum class BladeModeDirection { chordwise, flapwise, torsion };
/// "chordwise", "flapwise", "torsion" (the modes-YAML names).
const char* to_string(BladeModeDirection d);

/// A mode shape and its derivatives at one span position. Units as in modes.hpp: v, w in
/// the mode's normalisation (see RotatingBeamModes), slopes in 1/m, curvatures in 1/m^2.
struct ModeShapePoint {
  double v = 0, dv = 0, ddv = 0;        ///< lag v, v', v''
  double w = 0, dw = 0, ddw = 0;        ///< flap w, w', w''
  double phi = 0, dphi = 0, ddphi = 0;  ///< twist phi, phi', phi'' (phi'' piecewise constant)
};

/// Options of the discretisation.
struct RotatingBeamOptions {
  /// At most this many elements: the eigenproblem is dense, 7 degrees of freedom per element,
  /// so time and memory grow as elements^3 and elements^2 (measured with `beamsense modes
  /// rotating`, 8 modes: 200 elements 3.0 s and 131 MiB, 300 elements 8.4 s and 284 MiB;
  /// 2000 elements ran out of 9 GiB).
  static constexpr int max_elements = 200;
  int elements = 40;  ///< number of equal finite elements, 1 .. max_elements
};

/// The modes of one operating point, in increasing frequency order.
/// Normalisation: each mode is scaled so that its dominant component (its direction) is +1
/// at the tip (if that component vanishes at the tip, its largest magnitude along the span
/// is +1 in absolute value).
class RotatingBeamModes {
 public:
  int count() const { return static_cast<int>(omega_.size()); }
  /// Natural frequency [rad/s]; a negative number -sqrt(-lambda) marks a statically
  /// unstable mode (negative stiffness eigenvalue lambda, e.g. lag divergence).
  double frequency_rad_s(int i) const { return omega_[static_cast<std::size_t>(i)]; }
  double frequency_hz(int i) const;
  BladeModeDirection direction(int i) const { return direction_[static_cast<std::size_t>(i)]; }
  /// Kinetic-energy share (chordwise, flapwise, torsion) of mode i, sums to 1.
  Eigen::Vector3d energy_share(int i) const { return share_.col(i); }
  /// Shape of mode i at span position xi in [0, length]. v'', w'' and phi' are continuous
  /// within an element only: at an element node, side >= 0 takes the element on the
  /// outboard side, side < 0 the inboard one.
  ModeShapePoint shape(int i, double xi, int side = 1) const;
  /// Frequencies [Hz] of the modes classified as `d`, in order.
  std::vector<double> frequencies_hz(BladeModeDirection d) const;
  /// Indices of the modes classified as `d`, in order.
  std::vector<int> modes_of(BladeModeDirection d) const;
  double length() const { return length_; }
  const RotorState& state() const { return state_; }
  /// The finite-element node positions [m].
  std::vector<double> nodes() const;

 private:
  friend class RotatingBeamSolver;
  double length_ = 0.0;
  int elements_ = 0;
  RotorState state_;
  std::vector<double> omega_;
  std::vector<BladeModeDirection> direction_;
  Eigen::Matrix3Xd share_;
  Eigen::MatrixXd dofs_;  // full dof vectors (clamped root included), one column per mode
};

/// The solver for one blade: the property table is checked once; `solve` assembles and
/// solves the dense generalised eigenproblem K x = omega^2 M x for a rotor state.
class RotatingBeamSolver {
 public:
  /// @throws InputError naming the field for a bad table (non-positive stiffness or mass,
  /// negative inertia, non-increasing xi, table not spanning [0, length], ...) or options
  /// (elements outside 1 .. RotatingBeamOptions::max_elements).
  explicit RotatingBeamSolver(BladeProperties blade, RotatingBeamOptions options = {});
  /// The lowest `modes` modes at `state`.
  /// @throws InputError for omega < 0, hub_radius < 0, |precone| >= pi/2, modes < 1 or more
  /// modes than degrees of freedom.
  RotatingBeamModes solve(const RotorState& state, int modes) const;
  const BladeProperties& blade() const { return blade_; }
  int elements() const { return options_.elements; }
  /// Centrifugal tension T(xi) [N] at a rotor state (exposed for tests and docs).
  double tension(const RotorState& state, double xi) const;

 private:
  BladeSection at(double xi) const;  // linear interpolation of the table
  BladeProperties blade_;
  RotatingBeamOptions options_;
  std::vector<double> cumulative_;  // int_xi_j^L m ds and int_xi_j^L m s ds at table rows (interleaved)
};

/// One row of a Campbell diagram.
struct CampbellRow {
  double omega = 0.0;  ///< rotor speed [rad/s]
  int mode = 0;        ///< mode index at that speed (0-based, frequency order)
  BladeModeDirection direction = BladeModeDirection::flapwise;
  double frequency_hz = 0.0;
};

/// Campbell sweep: `steps` + 1 equally spaced speeds from 0 to `max_factor` * nominal.omega
/// (hub radius and precone of `nominal`), the lowest `modes` modes at each.
/// @throws InputError for steps < 1, max_factor <= 0 and the errors of solve().
std::vector<CampbellRow> campbell_sweep(const RotatingBeamSolver& solver, const RotorState& nominal,
                                        int modes, int steps = 24, double max_factor = 1.2);

/// Writes rows as CSV with the header `omega,mode,direction,frequency_hz` (omega in rad/s).
void write_campbell_csv(std::ostream& out, const std::vector<CampbellRow>& rows);

/// Writes the modes as a modes YAML file (docs/file-formats.md): one entry per mode, in
/// frequency order, with its classified direction, `frequency_hz`, and its dominant
/// component only (w for flapwise, v for chordwise, phi for torsion) as value/d1/d2 at
/// `xi` (empty: the element nodes). The coupling into the other directions is not written
/// (the format has one direction per mode).
/// @throws InputError if xi is not strictly increasing within [0, length] or has < 4 points.
void write_rotating_modes_yaml(std::ostream& out, const RotatingBeamModes& modes, std::vector<double> xi = {},
                      const std::string& description = {});

/// The first `count` modes classified as `direction`, as a ModeSet for the reconstruction
/// (the dominant component only, as in the modes YAML: w for flapwise, v for chordwise, phi
/// for torsion), evaluated directly from the finite elements, with frequencies_hz().
/// @throws InputError if `modes` has fewer than `count` modes of that direction.
std::shared_ptr<const ModeSet> as_mode_set(const RotatingBeamModes& modes, BladeModeDirection direction, int count);

}  // namespace beamsense
