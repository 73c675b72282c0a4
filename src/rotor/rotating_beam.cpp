#include "beamsense/rotor/rotating_beam.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numbers>
#include <ostream>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "beamsense/core/error.hpp"

namespace beamsense {

namespace {

// Element dofs: [v1, v1', w1, w1', phi1, v2, v2', w2, w2', phi2, phi_mid].
constexpr int kNodeDofs = 5;
constexpr int kElementDofs = 11;
using ElementVector = Eigen::Matrix<double, 1, kElementDofs>;
using ElementMatrix = Eigen::Matrix<double, kElementDofs, kElementDofs>;

// 6-point Gauss-Legendre rule on [0, 1] (exact to degree 11).
constexpr std::array<double, 6> kGaussX = {0.033765242898423986, 0.16939530676686776, 0.38069040695840156,
                                           0.61930959304159845, 0.83060469323313224, 0.96623475710157601};
constexpr std::array<double, 6> kGaussW = {0.085662246189585178, 0.18038078652406930, 0.23395696728634552,
                                           0.23395696728634552, 0.18038078652406930, 0.085662246189585178};

struct Basis {
  ElementVector v0, v1, v2, w0, w1, w2, p0, p1, p2;
};

// Hermite cubic (v, w) and quadratic Lagrange (phi) shape functions at local s in [0, 1].
Basis basis(double s, double h) {
  Basis b;
  const double s2 = s * s, s3 = s2 * s;
  const double H0[4] = {1 - 3 * s2 + 2 * s3, h * (s - 2 * s2 + s3), 3 * s2 - 2 * s3, h * (-s2 + s3)};
  const double H1[4] = {(-6 * s + 6 * s2) / h, 1 - 4 * s + 3 * s2, (6 * s - 6 * s2) / h, -2 * s + 3 * s2};
  const double H2[4] = {(-6 + 12 * s) / (h * h), (-4 + 6 * s) / h, (6 - 12 * s) / (h * h), (-2 + 6 * s) / h};
  const double L0[3] = {1 - 3 * s + 2 * s2, -s + 2 * s2, 4 * s - 4 * s2};  // phi1, phi2, phi_mid
  const double L1[3] = {(-3 + 4 * s) / h, (-1 + 4 * s) / h, (4 - 8 * s) / h};
  const double L2[3] = {4 / (h * h), 4 / (h * h), -8 / (h * h)};
  for (ElementVector* e : {&b.v0, &b.v1, &b.v2, &b.w0, &b.w1, &b.w2, &b.p0, &b.p1, &b.p2}) e->setZero();
  const int vi[4] = {0, 1, 5, 6}, wi[4] = {2, 3, 7, 8}, pi[3] = {4, 9, 10};
  for (int k = 0; k < 4; ++k) {
    b.v0(vi[k]) = H0[k];
    b.v1(vi[k]) = H1[k];
    b.v2(vi[k]) = H2[k];
    b.w0(wi[k]) = H0[k];
    b.w1(wi[k]) = H1[k];
    b.w2(wi[k]) = H2[k];
  }
  for (int k = 0; k < 3; ++k) {
    b.p0(pi[k]) = L0[k];
    b.p1(pi[k]) = L1[k];
    b.p2(pi[k]) = L2[k];
  }
  return b;
}

// Global index of element e's local dof j (full numbering, root node included).
int global_dof(int elements, int e, int j) {
  if (j < kNodeDofs) return kNodeDofs * e + j;
  if (j < 2 * kNodeDofs) return kNodeDofs * (e + 1) + (j - kNodeDofs);
  return kNodeDofs * (elements + 1) + e;
}

int full_dofs(int elements) { return kNodeDofs * (elements + 1) + elements; }

std::string where(std::size_t row, const char* field) {
  return "blade.sections[" + std::to_string(row) + "]." + field;
}

std::string num(double x) {
  std::ostringstream s;
  s << std::setprecision(12) << x;
  return s.str();
}

void check_finite(double x, const std::string& name) {
  if (!std::isfinite(x)) throw InputError(name + ": " + num(x) + "; expected a finite number");
}

}  // namespace

const char* to_string(BladeModeDirection d) {
  switch (d) {
    case BladeModeDirection::chordwise: return "chordwise";
    case BladeModeDirection::flapwise: return "flapwise";
    case BladeModeDirection::torsion: return "torsion";
  }
  return "?";
}

BladeProperties BladeProperties::uniform(double length, const BladeSection& s, double root_twist, double tip_twist) {
  BladeProperties b;
  b.length = length;
  BladeSection root = s, tip = s;
  root.xi = 0.0;
  tip.xi = length;
  root.twist = root_twist;
  tip.twist = tip_twist;
  b.sections = {root, tip};
  return b;
}

RotatingBeamSolver::RotatingBeamSolver(BladeProperties blade, RotatingBeamOptions options)
    : blade_(std::move(blade)), options_(options) {
  const double L = blade_.length;
  check_finite(L, "blade.length");
  if (L <= 0) throw InputError("blade.length: " + num(L) + " m; expected a blade length > 0");
  if (options_.elements < 1 || options_.elements > RotatingBeamOptions::max_elements)
    throw InputError("options.elements: " + std::to_string(options_.elements) + " elements; expected 1 to " +
                     std::to_string(RotatingBeamOptions::max_elements) + " elements (docs/rotor.md)");
  const auto& t = blade_.sections;
  if (t.size() < 2)
    throw InputError("blade.sections: " + std::to_string(t.size()) +
                     " rows; expected at least 2 rows (root at xi = 0 and tip at xi = length)");
  for (std::size_t j = 0; j < t.size(); ++j) {
    const BladeSection& s = t[j];
    for (auto [x, f] : {std::pair{s.xi, "xi"}, std::pair{s.ei_flap, "ei_flap"}, std::pair{s.ei_lag, "ei_lag"},
                        std::pair{s.gj, "gj"}, std::pair{s.mass, "mass"}, std::pair{s.i_flap, "i_flap"},
                        std::pair{s.i_lag, "i_lag"}, std::pair{s.twist, "twist"}, std::pair{s.cg_offset, "cg_offset"}})
      check_finite(x, where(j, f));
    if (j > 0 && !(s.xi > t[j - 1].xi))
      throw InputError(where(j, "xi") + ": " + num(s.xi) + " m after " + num(t[j - 1].xi) +
                       " m; expected strictly increasing span positions");
    if (s.ei_flap <= 0) throw InputError(where(j, "ei_flap") + ": " + num(s.ei_flap) + " N m^2; expected a flapwise bending stiffness > 0");
    if (s.ei_lag <= 0) throw InputError(where(j, "ei_lag") + ": " + num(s.ei_lag) + " N m^2; expected a chordwise bending stiffness > 0");
    if (s.gj <= 0) throw InputError(where(j, "gj") + ": " + num(s.gj) + " N m^2; expected a torsional stiffness > 0");
    if (s.mass <= 0) throw InputError(where(j, "mass") + ": " + num(s.mass) + " kg/m; expected a mass per length > 0");
    if (s.i_flap < 0) throw InputError(where(j, "i_flap") + ": " + num(s.i_flap) + " kg m; expected a mass moment of inertia >= 0");
    if (s.i_lag < 0) throw InputError(where(j, "i_lag") + ": " + num(s.i_lag) + " kg m; expected a mass moment of inertia >= 0");
    if (!(s.i_flap + s.i_lag > s.mass * s.cg_offset * s.cg_offset))
      throw InputError(where(j, "i_lag") + ": i_flap + i_lag = " + num(s.i_flap + s.i_lag) +
                       " kg m; expected more than mass * cg_offset^2 = " + num(s.mass * s.cg_offset * s.cg_offset) +
                       " kg m (the inertias are about the elastic axis and include the offset mass)");
  }
  if (std::abs(t.front().xi) > 1e-12 * L)
    throw InputError(where(0, "xi") + ": " + num(t.front().xi) + " m; expected the first row at the root, xi = 0");
  if (std::abs(t.back().xi - L) > 1e-9 * L)
    throw InputError(where(t.size() - 1, "xi") + ": " + num(t.back().xi) + " m; expected the last row at the tip, xi = blade.length = " + num(L) + " m");
  // Cumulative integrals from the tip: A_j = int_{xi_j}^L m ds (trapezoid, exact for linear m),
  // B_j = int_{xi_j}^L m s ds (Simpson, exact for the quadratic integrand).
  cumulative_.assign(2 * t.size(), 0.0);
  for (std::size_t j = t.size() - 1; j-- > 0;) {
    const double a = t[j].xi, b = t[j + 1].xi, ma = t[j].mass, mb = t[j + 1].mass;
    const double mm = 0.5 * (ma + mb), c = 0.5 * (a + b);
    cumulative_[2 * j] = cumulative_[2 * j + 2] + 0.5 * (b - a) * (ma + mb);
    cumulative_[2 * j + 1] = cumulative_[2 * j + 3] + (b - a) / 6.0 * (ma * a + 4 * mm * c + mb * b);
  }
}

BladeSection RotatingBeamSolver::at(double xi) const {
  const auto& t = blade_.sections;
  auto it = std::upper_bound(t.begin(), t.end(), xi, [](double x, const BladeSection& s) { return x < s.xi; });
  std::size_t j = it == t.begin() ? 0 : static_cast<std::size_t>(it - t.begin()) - 1;
  if (j >= t.size() - 1) j = t.size() - 2;
  const BladeSection &a = t[j], &b = t[j + 1];
  const double f = (xi - a.xi) / (b.xi - a.xi);
  const auto lerp = [f](double x, double y) { return x + f * (y - x); };
  BladeSection s;
  s.xi = xi;
  s.ei_flap = lerp(a.ei_flap, b.ei_flap);
  s.ei_lag = lerp(a.ei_lag, b.ei_lag);
  s.gj = lerp(a.gj, b.gj);
  s.mass = lerp(a.mass, b.mass);
  s.i_flap = lerp(a.i_flap, b.i_flap);
  s.i_lag = lerp(a.i_lag, b.i_lag);
  s.twist = lerp(a.twist, b.twist);
  s.cg_offset = lerp(a.cg_offset, b.cg_offset);
  return s;
}

double RotatingBeamSolver::tension(const RotorState& state, double xi) const {
  // T(xi) = Omega^2 cos(beta_p) int_xi^L m(s) (e + s cos(beta_p)) ds: the span-wise component of
  // the centrifugal force (radius e + s cos beta_p from the axis) of the mass outboard.
  const auto& t = blade_.sections;
  auto it = std::upper_bound(t.begin(), t.end(), xi, [](double x, const BladeSection& s) { return x < s.xi; });
  std::size_t j = it == t.begin() ? 0 : static_cast<std::size_t>(it - t.begin()) - 1;
  if (j >= t.size() - 1) j = t.size() - 2;
  const double b = t[j + 1].xi, mx = at(xi).mass, mb = t[j + 1].mass;
  const double c = 0.5 * (xi + b), mc = 0.5 * (mx + mb);
  const double A = cumulative_[2 * j + 2] + 0.5 * (b - xi) * (mx + mb);
  const double B = cumulative_[2 * j + 3] + (b - xi) / 6.0 * (mx * xi + 4 * mc * c + mb * b);
  const double cb = std::cos(state.precone);
  return state.omega * state.omega * cb * (state.hub_radius * A + cb * B);
}

RotatingBeamModes RotatingBeamSolver::solve(const RotorState& state, int modes) const {
  check_finite(state.omega, "state.omega");
  check_finite(state.hub_radius, "state.hub_radius");
  check_finite(state.precone, "state.precone");
  if (state.omega < 0) throw InputError("state.omega: " + num(state.omega) + " rad/s; expected a rotor speed >= 0");
  if (state.hub_radius < 0)
    throw InputError("state.hub_radius: " + num(state.hub_radius) + " m; expected a hub radius >= 0");
  if (!(std::abs(state.precone) < std::numbers::pi / 2))
    throw InputError("state.precone: " + num(state.precone) + " rad; expected |precone| < pi/2");
  const int n = options_.elements;
  const int N = full_dofs(n), free = N - kNodeDofs;
  if (modes < 1 || modes > free)
    throw InputError("modes: " + std::to_string(modes) + "; expected 1 to " + std::to_string(free) +
                     " (the degrees of freedom of " + std::to_string(n) + " elements)");

  const double L = blade_.length, h = L / n, W2 = state.omega * state.omega;
  const double sp2 = std::sin(state.precone) * std::sin(state.precone);
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(N, N), M = K, Mv = K, Mw = K, Mp = K;
  for (int e = 0; e < n; ++e) {
    ElementMatrix ke = ElementMatrix::Zero(), me = ke, mve = ke, mwe = ke, mpe = ke;
    for (std::size_t g = 0; g < kGaussX.size(); ++g) {
      const double x = (e + kGaussX[g]) * h, dx = kGaussW[g] * h;
      const BladeSection s = at(x);
      const Basis b = basis(kGaussX[g], h);
      const double c = std::cos(s.twist), sn = std::sin(s.twist);
      // Bending stiffness in (Y, Z): kappa_eta = c v'' + s w'', kappa_zeta = -s v'' + c w''.
      const double d11 = s.ei_lag * c * c + s.ei_flap * sn * sn, d22 = s.ei_lag * sn * sn + s.ei_flap * c * c,
                   d12 = (s.ei_lag - s.ei_flap) * c * sn;
      const double T = tension(state, x), ip = s.i_flap + s.i_lag;
      ke += dx * (d11 * b.v2.transpose() * b.v2 + d12 * (b.v2.transpose() * b.w2 + b.w2.transpose() * b.v2) +
                  d22 * b.w2.transpose() * b.w2 + s.gj * b.p1.transpose() * b.p1 +
                  T * (b.v1.transpose() * b.v1 + b.w1.transpose() * b.w1) - s.mass * W2 * b.v0.transpose() * b.v0 +
                  s.mass * W2 * s.cg_offset * sn * (b.v0.transpose() * b.p0 + b.p0.transpose() * b.v0) -
                  s.mass * W2 * sp2 * b.w0.transpose() * b.w0 +
                  W2 * (s.i_lag - s.i_flap) * std::cos(2 * s.twist) * b.p0.transpose() * b.p0);
      mve += dx * s.mass * b.v0.transpose() * b.v0;
      mwe += dx * s.mass * b.w0.transpose() * b.w0;
      mpe += dx * ip * b.p0.transpose() * b.p0;
      me += dx * s.mass * s.cg_offset *
            (-sn * (b.v0.transpose() * b.p0 + b.p0.transpose() * b.v0) +
             c * (b.w0.transpose() * b.p0 + b.p0.transpose() * b.w0));
    }
    me += mve + mwe + mpe;
    for (int i = 0; i < kElementDofs; ++i)
      for (int j = 0; j < kElementDofs; ++j) {
        const int gi = global_dof(n, e, i), gj = global_dof(n, e, j);
        K(gi, gj) += ke(i, j);
        M(gi, gj) += me(i, j);
        Mv(gi, gj) += mve(i, j);
        Mw(gi, gj) += mwe(i, j);
        Mp(gi, gj) += mpe(i, j);
      }
  }
  // Clamped root: drop the root node's dofs.
  const Eigen::MatrixXd Kf = K.bottomRightCorner(free, free), Mf = M.bottomRightCorner(free, free);
  // The lowest modes are wanted, and a dense symmetric solver resolves eigenvalues to about
  // eps * (largest eigenvalue): solving the inverse problem M x = mu K x (mu = 1/omega^2)
  // gives the lowest modes to full relative precision. K is positive definite unless some
  // mode is statically unstable (strong lag softening); then the direct problem is solved.
  Eigen::VectorXd lambdas(modes);
  Eigen::MatrixXd vectors(free, modes);
  const Eigen::LLT<Eigen::MatrixXd> k_llt(Kf);
  bool solved = false;
  if (k_llt.info() == Eigen::Success) {
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(Mf, Kf, Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
    if (es.info() == Eigen::Success && es.eigenvalues()(free - modes) > 0) {
      for (int i = 0; i < modes; ++i) {
        lambdas(i) = 1.0 / es.eigenvalues()(free - 1 - i);
        vectors.col(i) = es.eigenvectors().col(free - 1 - i);
      }
      solved = true;
    }
  }
  if (!solved) {
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(Kf, Mf, Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
    if (es.info() != Eigen::Success)
      throw InputError("rotating beam: the eigenproblem did not converge; check the property table");
    lambdas = es.eigenvalues().head(modes);
    vectors = es.eigenvectors().leftCols(modes);
  }

  RotatingBeamModes out;
  out.length_ = L;
  out.elements_ = n;
  out.state_ = state;
  out.share_.resize(3, modes);
  out.dofs_ = Eigen::MatrixXd::Zero(N, modes);
  for (int i = 0; i < modes; ++i) {
    const double lambda = lambdas(i);
    out.omega_.push_back(lambda >= 0 ? std::sqrt(lambda) : -std::sqrt(-lambda));
    Eigen::VectorXd x = Eigen::VectorXd::Zero(N);
    x.tail(free) = vectors.col(i);
    const Eigen::Vector3d energy(x.dot(Mv * x), x.dot(Mw * x), x.dot(Mp * x));
    const Eigen::Vector3d share = energy / energy.sum();
    int dir = 0;
    share.maxCoeff(&dir);
    out.share_.col(i) = share;
    out.direction_.push_back(static_cast<BladeModeDirection>(dir));
    // Normalise: dominant component +1 at the tip (or max |.| = 1 if it vanishes there).
    const int comp = dir == 0 ? 0 : dir == 1 ? 2 : 4;
    double tip = x(kNodeDofs * n + comp), peak = 0.0;
    for (int j = 0; j <= n; ++j) peak = std::max(peak, std::abs(x(kNodeDofs * j + comp)));
    if (dir == 2)
      for (int e = 0; e < n; ++e) peak = std::max(peak, std::abs(x(kNodeDofs * (n + 1) + e)));
    const double scale = std::abs(tip) > 1e-6 * peak ? tip : peak;
    out.dofs_.col(i) = x / scale;
  }
  return out;
}

double RotatingBeamModes::frequency_hz(int i) const { return frequency_rad_s(i) / (2 * std::numbers::pi); }

std::vector<double> RotatingBeamModes::frequencies_hz(BladeModeDirection d) const {
  std::vector<double> f;
  for (int i = 0; i < count(); ++i)
    if (direction(i) == d) f.push_back(frequency_hz(i));
  return f;
}

std::vector<int> RotatingBeamModes::modes_of(BladeModeDirection d) const {
  std::vector<int> m;
  for (int i = 0; i < count(); ++i)
    if (direction(i) == d) m.push_back(i);
  return m;
}

std::vector<double> RotatingBeamModes::nodes() const {
  std::vector<double> x(static_cast<std::size_t>(elements_) + 1);
  for (int j = 0; j <= elements_; ++j) x[static_cast<std::size_t>(j)] = length_ * j / elements_;
  x.back() = length_;
  return x;
}

namespace {
ModeShapePoint evaluate_element(const Eigen::MatrixXd& dofs, int i, int elements, double length, int e, double xi) {
  const double h = length / elements;
  const double s = (xi - e * h) / h;
  const Basis b = basis(s, h);
  ElementVector q;
  for (int j = 0; j < kElementDofs; ++j) q(j) = dofs(global_dof(elements, e, j), i);
  ModeShapePoint p;
  p.v = b.v0.dot(q);
  p.dv = b.v1.dot(q);
  p.ddv = b.v2.dot(q);
  p.w = b.w0.dot(q);
  p.dw = b.w1.dot(q);
  p.ddw = b.w2.dot(q);
  p.phi = b.p0.dot(q);
  p.dphi = b.p1.dot(q);
  p.ddphi = b.p2.dot(q);
  return p;
}
}  // namespace

ModeShapePoint RotatingBeamModes::shape(int i, double xi, int side) const {
  if (i < 0 || i >= count()) throw InputError("mode " + std::to_string(i) + "; expected 0 to " + std::to_string(count() - 1));
  if (!(xi >= -1e-12 * length_ && xi <= length_ * (1 + 1e-12)))
    throw InputError("xi: " + num(xi) + " m; expected a span position in [0, " + num(length_) + "] m");
  const double h = length_ / elements_;
  const double r = xi / h;
  int e = static_cast<int>(std::floor(r));
  const long k = std::lround(r);
  if (side < 0 && std::abs(r - k) < 1e-9) e = static_cast<int>(k) - 1;
  e = std::clamp(e, 0, elements_ - 1);
  return evaluate_element(dofs_, i, elements_, length_, e, xi);
}

std::vector<CampbellRow> campbell_sweep(const RotatingBeamSolver& solver, const RotorState& nominal, int modes,
                                        int steps, double max_factor) {
  if (steps < 1) throw InputError("campbell.steps: " + std::to_string(steps) + "; expected at least 1 step");
  if (!(max_factor > 0) || !std::isfinite(max_factor))
    throw InputError("campbell.max_factor: " + num(max_factor) + "; expected a factor > 0 (e.g. 1.2)");
  if (!(nominal.omega >= 0)) throw InputError("state.omega: " + num(nominal.omega) + " rad/s; expected a rotor speed >= 0");
  std::vector<CampbellRow> rows;
  for (int k = 0; k <= steps; ++k) {
    RotorState s = nominal;
    s.omega = nominal.omega * max_factor * k / steps;
    const RotatingBeamModes m = solver.solve(s, modes);
    for (int i = 0; i < m.count(); ++i) rows.push_back({s.omega, i, m.direction(i), m.frequency_hz(i)});
  }
  return rows;
}

void write_campbell_csv(std::ostream& out, const std::vector<CampbellRow>& rows) {
  out << "omega,mode,direction,frequency_hz\n";
  out << std::setprecision(10);
  for (const CampbellRow& r : rows)
    out << r.omega << ',' << r.mode << ',' << to_string(r.direction) << ',' << r.frequency_hz << '\n';
}

void write_rotating_modes_yaml(std::ostream& out, const RotatingBeamModes& modes, std::vector<double> xi,
                      const std::string& description) {
  const double L = modes.length();
  if (xi.empty()) xi = modes.nodes();
  if (xi.size() < 4) throw InputError("xi: " + std::to_string(xi.size()) + " points; expected at least 4 span positions");
  for (std::size_t j = 0; j < xi.size(); ++j) {
    if (!(xi[j] >= 0 && xi[j] <= L * (1 + 1e-12)))
      throw InputError("xi[" + std::to_string(j) + "]: " + num(xi[j]) + " m; expected a span position in [0, " + num(L) + "] m");
    if (j > 0 && !(xi[j] > xi[j - 1]))
      throw InputError("xi[" + std::to_string(j) + "]: " + num(xi[j]) + " m after " + num(xi[j - 1]) +
                       " m; expected strictly increasing span positions");
  }
  const auto list = [&](auto get) {
    std::ostringstream s;
    s << std::setprecision(15) << '[';
    for (std::size_t j = 0; j < xi.size(); ++j) s << (j ? ", " : "") << get(j);
    s << ']';
    return s.str();
  };
  std::string desc = description;
  if (desc.empty()) {
    std::ostringstream d;
    d << std::setprecision(8) << "beamsense rotating beam FE, " << modes.count() << " modes, omega "
      << modes.state().omega << " rad/s, hub radius " << modes.state().hub_radius << " m, precone "
      << modes.state().precone << " rad";
    desc = d.str();
  }
  std::string quoted;
  for (char c : desc) {
    if (c == '"' || c == '\\') quoted += '\\';
    quoted += c;
  }
  out << "beamsense_modes: 1\n";
  out << "description: \"" << quoted << "\"\n";
  out << std::setprecision(15) << "length: " << L << "\n";
  out << "xi: " << list([&](std::size_t j) { return xi[j]; }) << "\n";
  out << "modes:\n";
  const std::vector<double> nodes = modes.nodes();
  const double h = L / (nodes.size() - 1);
  for (int i = 0; i < modes.count(); ++i) {
    const BladeModeDirection d = modes.direction(i);
    // Second derivatives are discontinuous at element nodes: there, the mean of both sides.
    std::vector<ModeShapePoint> p(xi.size());
    for (std::size_t j = 0; j < xi.size(); ++j) {
      p[j] = modes.shape(i, xi[j]);
      const double r = xi[j] / h;
      const long k = std::lround(r);
      if (k > 0 && k < static_cast<long>(nodes.size()) - 1 && std::abs(r - k) < 1e-9) {
        const ModeShapePoint l = modes.shape(i, xi[j], -1);
        p[j].ddv = 0.5 * (p[j].ddv + l.ddv);
        p[j].ddw = 0.5 * (p[j].ddw + l.ddw);
        p[j].dphi = 0.5 * (p[j].dphi + l.dphi);
        p[j].ddphi = 0.5 * (p[j].ddphi + l.ddphi);
      }
    }
    const auto q = [&](int k) {
      return [&, k](std::size_t j) {
        const ModeShapePoint& s = p[j];
        switch (d) {
          case BladeModeDirection::chordwise: return k == 0 ? s.v : k == 1 ? s.dv : s.ddv;
          case BladeModeDirection::flapwise: return k == 0 ? s.w : k == 1 ? s.dw : s.ddw;
          case BladeModeDirection::torsion: return k == 0 ? s.phi : k == 1 ? s.dphi : s.ddphi;
        }
        return 0.0;
      };
    };
    out << "  - direction: " << to_string(d) << "\n";
    out << std::setprecision(12) << "    frequency_hz: " << std::max(0.0, modes.frequency_hz(i)) << "\n";
    out << "    value: " << list(q(0)) << "\n";
    out << "    d1: " << list(q(1)) << "\n";
    out << "    d2: " << list(q(2)) << "\n";
  }
}

namespace {

class RotatingModeSet final : public ModeSet {
 public:
  RotatingModeSet(RotatingBeamModes modes, BladeModeDirection d, std::vector<int> index)
      : modes_(std::move(modes)), direction_(d), index_(std::move(index)) {}
  int count() const override { return static_cast<int>(index_.size()); }
  void evaluate(double xi, int derivative, Eigen::Ref<Eigen::VectorXd> out) const override {
    for (std::size_t j = 0; j < index_.size(); ++j) {
      if (derivative == 3) {  // the slope of n'' (linear on each element): a central difference
        const double L = modes_.length(), h = 1e-4 * L;
        const double x0 = std::clamp(xi - h, 0.0, L), x1 = std::clamp(xi + h, 0.0, L);
        const ModeShapePoint a = modes_.shape(index_[j], x0), b = modes_.shape(index_[j], x1);
        const double qa[3] = {a.ddv, a.ddw, a.ddphi}, qb[3] = {b.ddv, b.ddw, b.ddphi};
        const int d = static_cast<int>(direction_);
        out(static_cast<Eigen::Index>(j)) = (qb[d] - qa[d]) / (x1 - x0);
        continue;
      }
      const ModeShapePoint p = modes_.shape(index_[j], std::clamp(xi, 0.0, modes_.length()));
      const double q[3][3] = {{p.v, p.dv, p.ddv}, {p.w, p.dw, p.ddw}, {p.phi, p.dphi, p.ddphi}};
      out(static_cast<Eigen::Index>(j)) = q[static_cast<int>(direction_)][std::clamp(derivative, 0, 2)];  // 0..2 (3 above)
    }
  }
  std::string describe() const override {
    std::ostringstream s;
    s << std::setprecision(6) << "rotating beam FE, " << count() << ' ' << to_string(direction_) << " modes at "
      << modes_.state().omega << " rad/s";
    return s.str();
  }
  std::vector<double> frequencies_hz() const override {
    std::vector<double> f;
    for (int i : index_) f.push_back(modes_.frequency_hz(i));
    return f;
  }

 private:
  RotatingBeamModes modes_;
  BladeModeDirection direction_;
  std::vector<int> index_;
};

}  // namespace

std::shared_ptr<const ModeSet> as_mode_set(const RotatingBeamModes& modes, BladeModeDirection direction, int count) {
  std::vector<int> index = modes.modes_of(direction);
  if (count < 0 || static_cast<int>(index.size()) < count)
    throw InputError(std::string("modes.") + to_string(direction) + ".count: " + std::to_string(count) + "; the solve has " +
                     std::to_string(index.size()) + " " + to_string(direction) +
                     " modes; expected 0 to that number (solve for more modes)");
  index.resize(static_cast<std::size_t>(count));
  return std::make_shared<const RotatingModeSet>(modes, direction, std::move(index));
}

}  // namespace beamsense
