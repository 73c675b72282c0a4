#include "beamsense/core/modes.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "beamsense/core/error.hpp"
#include "spline.hpp"

namespace beamsense {

const char* to_string(ModeDirection d) {
  switch (d) {
    case ModeDirection::chordwise: return "chordwise";
    case ModeDirection::flapwise: return "flapwise";
    case ModeDirection::torsion: return "torsion";
    case ModeDirection::axial: return "axial";
    case ModeDirection::skip: return "skip";
  }
  return "?";
}

ModeDirection parse_mode_direction(const std::string& name) {
  for (ModeDirection d : {ModeDirection::chordwise, ModeDirection::flapwise, ModeDirection::torsion,
                          ModeDirection::axial, ModeDirection::skip})
    if (name == to_string(d)) return d;
  throw InputError(fmt::format("unknown mode direction '{}'; expected chordwise, flapwise, torsion, axial or skip", name));
}

Eigen::MatrixXd ModeSet::matrix(const std::vector<double>& xi, int derivative) const {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(xi.size()), count());
  Eigen::VectorXd row(count());
  for (std::size_t i = 0; i < xi.size(); ++i) {
    evaluate(xi[i], derivative, row);
    m.row(static_cast<Eigen::Index>(i)) = row.transpose();
  }
  return m;
}

namespace {
void check_length_count(double length, int count, const char* what) {
  if (!(length > 0.0) || !std::isfinite(length))
    throw InputError(fmt::format("{}: beam length must be a positive number of metres, got {}", what, length));
  if (count < 0) throw InputError(fmt::format("{}: mode count must be >= 0, got {}", what, count));
}
}  // namespace

// ---- cantilever bending ------------------------------------------------------

double CantileverBendingModes::cantilever_root(int i) {
  // cos k cosh k = -1  <=>  f(k) = cos k + 1/cosh k = 0, which stays O(1) for large k.
  double k = i == 0 ? 1.8751040687 : i == 1 ? 4.6940911330 : (2.0 * i + 1.0) * std::numbers::pi / 2.0;
  for (int it = 0; it < 50; ++it) {
    const double e = std::exp(-k);
    const double sech = 2.0 * e / (1.0 + e * e);
    const double f = std::cos(k) + sech;
    const double df = -std::sin(k) - sech * std::tanh(k);
    const double step = f / df;
    k -= step;
    if (std::abs(step) < 1e-15 * k) break;
  }
  return k;
}

CantileverBendingModes::CantileverBendingModes(double length, int count) : length_(length) {
  check_length_count(length, count, "cantilever bending modes");
  for (int i = 0; i < count; ++i) {
    const double k = cantilever_root(i);
    // s_k = (cosh k + cos k) / (sinh k + sin k); 1 - s_k = e^-k * C with C below, so that
    // (1 - s_k) e^y = C e^(y - k) never overflows nor cancels (CONVENTIONS: stable form).
    const double e = std::exp(-k);
    const double C = 2.0 * (std::sin(k) - std::cos(k) - e) / (1.0 - e * e + 2.0 * e * std::sin(k));
    k_.push_back(k);
    one_minus_s_.push_back(C);  // stored as C: (1 - s) e^y = C e^(y-k)
    s_.push_back(1.0 - C * e);
  }
}

void CantileverBendingModes::evaluate(double xi, int derivative, Eigen::Ref<Eigen::VectorXd> out) const {
  for (std::size_t i = 0; i < k_.size(); ++i) {
    const double k = k_[i], s = s_[i], C = one_minus_s_[i];
    const double y = k * xi / length_;
    const double ep = C * std::exp(y - k);   // (1 - s) e^y
    const double em = (1.0 + s) * std::exp(-y);  // (1 + s) e^-y
    const double c = std::cos(y), sn = std::sin(y);
    double val = 0.0;
    // Un-normalised phi = cosh y - cos y - s (sinh y - sin y) = (ep + em)/2 - cos y + s sin y.
    switch (derivative) {
      case 0: val = 0.5 * (ep + em) - c + s * sn; break;
      case 1: val = (0.5 * (ep - em) + sn + s * c) * (k / length_); break;
      case 2: val = (0.5 * (ep + em) + c - s * sn) * (k / length_) * (k / length_); break;
      case 3: val = (0.5 * (ep - em) - sn - s * c) * std::pow(k / length_, 3); break;
      default: val = 0.0;
    }
    out[static_cast<Eigen::Index>(i)] = 0.5 * val;  // |phi(l)| = 2 exactly: unit tip displacement
  }
}

std::string CantileverBendingModes::describe() const {
  return fmt::format("analytic cantilever bending, {} modes", k_.size());
}

// ---- cantilever torsion ------------------------------------------------------

CantileverTorsionModes::CantileverTorsionModes(double length, int count) : length_(length), count_(count) {
  check_length_count(length, count, "cantilever torsion modes");
}

void CantileverTorsionModes::evaluate(double xi, int derivative, Eigen::Ref<Eigen::VectorXd> out) const {
  for (int i = 0; i < count_; ++i) {
    const double c = (2.0 * (i + 1) - 1.0) * std::numbers::pi / (2.0 * length_);
    const double a = c * xi;
    double val = 0.0;
    switch (derivative) {
      case 0: val = std::sin(a); break;
      case 1: val = c * std::cos(a); break;
      case 2: val = -c * c * std::sin(a); break;
      case 3: val = -c * c * c * std::cos(a); break;
      default: val = 0.0;
    }
    out[i] = val;
  }
}

std::string CantileverTorsionModes::describe() const {
  return fmt::format("analytic cantilever torsion, {} modes", count_);
}

// ---- static load shapes ------------------------------------------------------

CantileverStaticShapes::CantileverStaticShapes(double length, int count, Kind kind)
    : length_(length), count_(count), kind_(kind) {
  check_length_count(length, count, kind == Kind::torsion ? "static torsion shapes" : "static bending shapes");
}

int CantileverStaticShapes::exponent(int i) const {
  if (kind_ == Kind::torsion) return i;
  return i == 0 ? 1 : i == 1 ? 2 : i == 2 ? 0 : i;  // tip force, uniform load, tip moment, ...
}

void CantileverStaticShapes::evaluate(double xi, int derivative, Eigen::Ref<Eigen::VectorXd> out) const {
  const double L = length_, s = xi / L, r = 1.0 - s;
  for (int i = 0; i < count_; ++i) {
    const int m = exponent(i);
    // r^k with r^0 = 1 and r^(negative) never used with a nonzero factor.
    const auto pw = [r](int k) { return k < 0 ? 0.0 : std::pow(r, k); };
    double val = 0.0;
    if (kind_ == Kind::torsion) {  // n = 1 - r^(m+1), n' = (m+1) r^m / L
      switch (derivative) {
        case 0: val = 1.0 - pw(m + 1); break;
        case 1: val = (m + 1) * pw(m) / L; break;
        case 2: val = -(m + 1.0) * m * pw(m - 1) / (L * L); break;
        case 3: val = (m + 1.0) * m * (m - 1.0) * pw(m - 2) / (L * L * L); break;
        default: val = 0.0;
      }
    } else {  // n'' = (m+2) r^m / L^2
      const double c = (m + 2.0) / (m + 1.0);
      switch (derivative) {
        case 0: val = c * (s - (1.0 - pw(m + 2)) / (m + 2.0)); break;
        case 1: val = c * (1.0 - pw(m + 1)) / L; break;
        case 2: val = (m + 2.0) * pw(m) / (L * L); break;
        case 3: val = -(m + 2.0) * m * pw(m - 1) / (L * L * L); break;
        default: val = 0.0;
      }
    }
    out[i] = val;
  }
}

std::string CantileverStaticShapes::describe() const {
  return fmt::format("static cantilever {} shapes, {}", kind_ == Kind::torsion ? "torsion" : "bending", count_);
}

// ---- warping restrained at the root -------------------------------------------

WarpingRestrainedTorsion::WarpingRestrainedTorsion(std::shared_ptr<const ModeSet> free_warping, double k)
    : free_(std::move(free_warping)), k_(k) {
  if (!free_) throw InputError("warping-restrained torsion: the free-warping shapes are null: expected a mode set");
  if (!(std::isfinite(k) && k > 0.0))
    throw InputError(fmt::format("warping-restrained torsion: decay rate k = {} 1/m: expected a positive finite value "
                                 "(k = sqrt(G J / (E Gamma)))",
                                 k));
  root_slope_ = Eigen::VectorXd::Zero(free_->count());
  free_->evaluate(0.0, 1, root_slope_);
}

void WarpingRestrainedTorsion::evaluate(double xi, int derivative, Eigen::Ref<Eigen::VectorXd> out) const {
  free_->evaluate(xi, derivative, out);
  const double e = std::exp(-k_ * xi);
  double b = 0.0;  // the j-th derivative of (1 - e^(-k x)) / k
  switch (derivative) {
    case 0: b = -std::expm1(-k_ * xi) / k_; break;
    case 1: b = e; break;
    case 2: b = -k_ * e; break;
    case 3: b = k_ * k_ * e; break;
    default: b = 0.0;
  }
  out -= b * root_slope_;
}

std::string WarpingRestrainedTorsion::describe() const {
  return fmt::format("{}, root warping restrained (k = {:.4g} 1/m)", free_->describe(), k_);
}

// ---- concatenated ------------------------------------------------------------

ConcatenatedModes::ConcatenatedModes(std::vector<std::shared_ptr<const ModeSet>> parts) : parts_(std::move(parts)) {
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    if (!parts_[i]) throw InputError(fmt::format("concatenated modes: part {} is null: expected a mode set", i + 1));
    count_ += parts_[i]->count();
  }
}

void ConcatenatedModes::evaluate(double xi, int derivative, Eigen::Ref<Eigen::VectorXd> out) const {
  Eigen::Index at = 0;
  for (const auto& part : parts_) {
    const Eigen::Index n = part->count();
    part->evaluate(xi, derivative, out.segment(at, n));
    at += n;
  }
}

std::string ConcatenatedModes::describe() const {
  std::string text;
  for (const auto& part : parts_) text += (text.empty() ? "" : " + ") + part->describe();
  return text;
}

std::vector<double> ConcatenatedModes::frequencies_hz() const {
  std::vector<double> all;
  for (const auto& part : parts_) {
    const std::vector<double> f = part->frequencies_hz();
    if (static_cast<int>(f.size()) != part->count()) return {};  // one per mode, or none
    all.insert(all.end(), f.begin(), f.end());
  }
  return all;
}

// ---- tabulated ---------------------------------------------------------------

struct TabulatedModes::Splines {
  // Per mode: splines of the value and (when given) of d1 and d2.
  std::vector<detail::CubicSpline> value, d1, d2;
};

TabulatedModes::TabulatedModes(std::vector<double> xi, Eigen::MatrixXd value, Eigen::MatrixXd d1,
                               Eigen::MatrixXd d2, std::vector<double> frequencies_hz, std::string name)
    : splines_(std::make_unique<Splines>()), frequencies_(std::move(frequencies_hz)), name_(std::move(name)) {
  const auto n = static_cast<Eigen::Index>(xi.size());
  if (n < 4) throw InputError(fmt::format("tabulated modes '{}': need at least 4 span points, got {}", name_, n));
  for (Eigen::Index i = 1; i < n; ++i)
    if (!(xi[i] > xi[i - 1]))
      throw InputError(fmt::format("tabulated modes '{}': span points must be strictly increasing "
                                   "(point {} at {} follows {})", name_, i + 1, xi[i], xi[i - 1]));
  if (value.rows() != n)
    throw InputError(fmt::format("tabulated modes '{}': values have {} rows for {} span points", name_,
                                 value.rows(), n));
  auto check = [&](const Eigen::MatrixXd& d, const char* what) {
    if (d.size() != 0 && (d.rows() != n || d.cols() != value.cols()))
      throw InputError(fmt::format("tabulated modes '{}': {} is {}x{}, expected {}x{} (points x modes)", name_,
                                   what, d.rows(), d.cols(), n, value.cols()));
    if (!d.allFinite()) throw InputError(fmt::format("tabulated modes '{}': {} has a non-finite value", name_, what));
  };
  check(value, "value");
  check(d1, "d1");
  check(d2, "d2");
  if (!frequencies_.empty() && static_cast<Eigen::Index>(frequencies_.size()) != value.cols())
    throw InputError(fmt::format("tabulated modes '{}': {} frequencies for {} modes", name_, frequencies_.size(),
                                 value.cols()));
  auto column = [&](const Eigen::MatrixXd& m, Eigen::Index j) {
    std::vector<double> c(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) c[static_cast<std::size_t>(i)] = m(i, j);
    return detail::CubicSpline(xi, std::move(c));
  };
  for (Eigen::Index j = 0; j < value.cols(); ++j) {
    splines_->value.push_back(column(value, j));
    if (d1.size() != 0) splines_->d1.push_back(column(d1, j));
    if (d2.size() != 0) splines_->d2.push_back(column(d2, j));
  }
}

TabulatedModes::~TabulatedModes() = default;

int TabulatedModes::count() const { return static_cast<int>(splines_->value.size()); }

void TabulatedModes::evaluate(double xi, int derivative, Eigen::Ref<Eigen::VectorXd> out) const {
  const Splines& s = *splines_;
  for (std::size_t j = 0; j < s.value.size(); ++j) {
    double val = 0.0;
    if (derivative == 0) {
      val = s.value[j](xi, 0);
    } else if (derivative == 1) {
      val = s.d1.empty() ? s.value[j](xi, 1) : s.d1[j](xi, 0);
    } else if (derivative == 2) {
      val = !s.d2.empty() ? s.d2[j](xi, 0) : !s.d1.empty() ? s.d1[j](xi, 1) : s.value[j](xi, 2);
    } else if (derivative == 3) {
      val = !s.d2.empty() ? s.d2[j](xi, 1) : !s.d1.empty() ? s.d1[j](xi, 2) : s.value[j](xi, 3);
    }
    out[static_cast<Eigen::Index>(j)] = val;
  }
}

std::string TabulatedModes::describe() const {
  return fmt::format("tabulated '{}', {} modes on {} points", name_, count(), splines_->value.empty() ? 0 :
                     splines_->value.front().knots().size());
}

}  // namespace beamsense
