#pragma once
/// @file modes.hpp
/// Layer core: shape functions n(xi) with first and second derivatives, one interface for
/// every source: analytical cantilever bending and torsion modes (thesis sec. 3.1) and
/// tabulated modes (FE-derived, thesis sec. 2.5 / 3.2).
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace beamsense {

/// Direction a mode is assigned to. `axial` and `skip` modes are not written to the modes file.
enum class ModeDirection { chordwise, flapwise, torsion, axial, skip };
/// "chordwise", "flapwise", "torsion", "axial", "skip".
const char* to_string(ModeDirection d);
/// @throws InputError for another name
ModeDirection parse_mode_direction(const std::string& name);


/// A set of shape functions of one direction (chordwise, flapwise or torsion).
class ModeSet {
 public:
  virtual ~ModeSet() = default;
  /// Number of modes in the set.
  virtual int count() const = 0;
  /// Writes d^k n_i / dxi^k at `xi` [m] for every mode i into `out` (size count()),
  /// k = `derivative` in {0, 1, 2, 3}. Units: n is dimensionless (bending: per unit tip
  /// displacement; torsion: per unit tip rotation), n' in 1/m, n'' in 1/m^2, n''' in 1/m^3
  /// (the slope of the curvature, for the transverse shear force V = -EI n''' r).
  virtual void evaluate(double xi, int derivative, Eigen::Ref<Eigen::VectorXd> out) const = 0;
  /// Short description for logs and reports ("analytic cantilever bending, 5 modes").
  virtual std::string describe() const = 0;
  /// Natural frequencies [Hz] when known (tabulated FE modes), empty otherwise.
  virtual std::vector<double> frequencies_hz() const { return {}; }
  /// Convenience: the derivative of every mode at every xi, (xi.size() x count()).
  Eigen::MatrixXd matrix(const std::vector<double>& xi, int derivative) const;
};

/// Clamped-free (cantilever) Euler-Bernoulli bending modes of a uniform beam (eq. 3.3-3.5):
/// n(x) = [cosh(kx/l) - cos(kx/l) - s_k (sinh(kx/l) - sin(kx/l))] / 2, so |n(l)| = 1 and
/// n(l) = (-1)^(i+1); k_i roots of cos k cosh k = -1. Evaluated in an exponentially
/// scaled form that stays accurate for high modes (CONVENTIONS: stable from mode 8 on).
class CantileverBendingModes final : public ModeSet {
 public:
  /// @throws InputError if length <= 0 or count < 0
  CantileverBendingModes(double length, int count);
  int count() const override { return static_cast<int>(k_.size()); }
  void evaluate(double xi, int derivative, Eigen::Ref<Eigen::VectorXd> out) const override;
  std::string describe() const override;
  /// Eigenvalue k_i (dimensionless) of mode i (0-based).
  double eigenvalue(int i) const { return k_[static_cast<std::size_t>(i)]; }
  /// k_i roots of cos k cosh k = -1, computed by Newton iteration on a scaled form.
  static double cantilever_root(int i);

 private:
  double length_;
  std::vector<double> k_, one_minus_s_, s_;  // per mode: k, 1 - s_k, s_k
};

/// Clamped-free torsion modes of a uniform shaft (eq. 3.1-3.2):
/// n(x) = sin((2i - 1) pi x / (2l)), unit rotation magnitude at the tip.
class CantileverTorsionModes final : public ModeSet {
 public:
  /// @throws InputError if length <= 0 or count < 0
  CantileverTorsionModes(double length, int count);
  int count() const override { return count_; }
  void evaluate(double xi, int derivative, Eigen::Ref<Eigen::VectorXd> out) const override;
  std::string describe() const override;

 private:
  double length_;
  int count_;
};

/// Static deflection shapes of a uniform cantilever (clamped at xi = 0, free at l), unit value
/// at the tip: the shapes of loads that no finite set of free-vibration modes represents (every
/// cantilever torsion mode has n' = 0 at the tip, so a tip torque's constant twist rate is out
/// of reach; every bending mode has n'' = 0 there). With s = xi / l:
/// - torsion, shape i = 0, 1, ...: twist rate n' proportional to (1 - s)^i, i.e. a tip torque
///   (n = s), a uniform distributed torque (n = 1 - (1 - s)^2), a torque growing toward the root ...;
///   n = 1 - (1 - s)^(i+1);
/// - bending, curvature n'' proportional to (1 - s)^m, m = 1, 2, 0, 3, 4, ... in that order: a
///   tip force (n = s^2 (3 - s)/2), a uniform load, a tip moment (n = s^2), then loads growing
///   toward the root; n = (m+2)/(m+1) [s - (1 - (1 - s)^(m+2))/(m+2)].
/// Together the first k span the polynomial twist rates (curvatures) of degree < k: a load
/// polynomial along the span of degree k-2 (k-3) is represented exactly.
class CantileverStaticShapes final : public ModeSet {
 public:
  enum class Kind { bending, torsion };
  /// @throws InputError if length <= 0 or count < 0
  CantileverStaticShapes(double length, int count, Kind kind);
  int count() const override { return count_; }
  void evaluate(double xi, int derivative, Eigen::Ref<Eigen::VectorXd> out) const override;
  std::string describe() const override;
  /// The exponent of shape i's twist rate (torsion) or curvature (bending) in (1 - s).
  int exponent(int i) const;

 private:
  double length_;
  int count_;
  Kind kind_;
};

/// Torsion shape functions whose root cannot warp (a clamp, Vlasov torsion), made from shapes
/// that let it warp freely (Saint-Venant: the analytic modes and static shapes):
/// n_r(x) = n(x) - n'(0) (1 - e^(-k x)) / k, so n_r(0) = 0 and n_r'(0) = 0, and
/// n_r' = n' - n'(0) e^(-k x) departs from n' only within a few 1/k of the root: the boundary
/// layer of G J phi' - E Gamma phi''' = T, with k = sqrt(G J / (E Gamma)) [1/m]. Beyond it the
/// twist is n - n'(0)/k: the twist a free-warping shape over-counts at the clamp. For a tip
/// torque (n = x / L) this is Vlasov's solution to within e^(-k L) (docs/method.md "Warping
/// restraint at the root"). The shapes are not renormalised: n_r(L) = 1 - n'(0)/k.
class WarpingRestrainedTorsion final : public ModeSet {
 public:
  /// @throws InputError for a null set or k not positive and finite
  WarpingRestrainedTorsion(std::shared_ptr<const ModeSet> free_warping, double k);
  int count() const override { return free_->count(); }
  void evaluate(double xi, int derivative, Eigen::Ref<Eigen::VectorXd> out) const override;
  std::string describe() const override;
  std::vector<double> frequencies_hz() const override { return free_->frequencies_hz(); }
  double decay_rate() const { return k_; }  ///< k [1/m]

 private:
  std::shared_ptr<const ModeSet> free_;
  double k_;
  Eigen::VectorXd root_slope_;  // n'(0) per shape
};

/// Several mode sets of one direction used as one, in the order given (e.g. static load shapes,
/// then vibration modes): mode i of the second set is mode count(first) + i.
class ConcatenatedModes final : public ModeSet {
 public:
  /// @throws InputError for a null set
  explicit ConcatenatedModes(std::vector<std::shared_ptr<const ModeSet>> parts);
  int count() const override { return count_; }
  void evaluate(double xi, int derivative, Eigen::Ref<Eigen::VectorXd> out) const override;
  std::string describe() const override;  ///< the parts' descriptions joined by " + "
  /// One frequency per mode when every part has them (empty otherwise: static shapes have none).
  std::vector<double> frequencies_hz() const override;
  const std::vector<std::shared_ptr<const ModeSet>>& parts() const { return parts_; }

 private:
  std::vector<std::shared_ptr<const ModeSet>> parts_;
  int count_ = 0;
};

/// Modes tabulated at span points (e.g. extracted from an FE modal analysis). Each given
/// quantity (value, and optionally first and second derivative) is interpolated by its own
/// not-a-knot cubic spline; a derivative not given is taken from the spline of the next
/// lower one. Outside the table the end polynomial pieces are extended.
class TabulatedModes final : public ModeSet {
 public:
  /// xi: strictly increasing span points [m] (>= 4); value/d1/d2: (xi.size() x modes);
  /// d1, d2 may be empty (0 x 0). `name` is used in describe().
  /// @throws InputError for too few points, non-increasing xi or mismatched sizes
  TabulatedModes(std::vector<double> xi, Eigen::MatrixXd value, Eigen::MatrixXd d1 = {},
                 Eigen::MatrixXd d2 = {}, std::vector<double> frequencies_hz = {},
                 std::string name = "tabulated");
  ~TabulatedModes() override;
  int count() const override;
  void evaluate(double xi, int derivative, Eigen::Ref<Eigen::VectorXd> out) const override;
  std::string describe() const override;
  std::vector<double> frequencies_hz() const override { return frequencies_; }

 private:
  struct Splines;
  std::unique_ptr<Splines> splines_;
  std::vector<double> frequencies_;
  std::string name_;
};

/// The three mode sets a model uses. Any may have zero modes (then that field is zero).
struct ModeSets {
  std::shared_ptr<const ModeSet> chordwise;  ///< n_v: displacement along Y
  std::shared_ptr<const ModeSet> flapwise;   ///< n_w: displacement along Z
  std::shared_ptr<const ModeSet> torsion;    ///< n_phi: elastic twist about +xi
};

}  // namespace beamsense
