// Numerical shape functions from FE modes (thesis sec. 2.5 with the corrected eq. 2.44).
#include "beamsense/fe/mode_extraction.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <fmt/core.h>

#include "beamsense/io/csv.hpp"
#include "beamsense/core/error.hpp"

namespace beamsense {


// ---- sections -----------------------------------------------------------------------------

namespace {

struct Plane {
  double x = 0.0;
  std::vector<int> nodes;
};

/// Node planes X = const (nodes within tol of each other, chained), sorted by X.
std::vector<Plane> node_planes(const FeModel& model, const std::vector<int>& usable, double tol) {
  std::vector<int> order = usable;
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return model.nodes[static_cast<std::size_t>(a)].x(0) < model.nodes[static_cast<std::size_t>(b)].x(0);
  });
  std::vector<Plane> planes;
  double last = 0.0, sum = 0.0;
  for (int i : order) {
    const double x = model.nodes[static_cast<std::size_t>(i)].x(0);
    if (planes.empty() || x - last > tol) {
      if (!planes.empty()) planes.back().x = sum / static_cast<double>(planes.back().nodes.size());
      planes.emplace_back();
      sum = 0.0;
    }
    planes.back().nodes.push_back(i);
    sum += x;
    last = x;
  }
  if (!planes.empty()) planes.back().x = sum / static_cast<double>(planes.back().nodes.size());
  return planes;
}

bool is_layered(std::size_t planes, std::size_t nodes, bool rotations) {
  return planes >= 3 && (rotations || 2 * planes <= nodes);
}

}  // namespace

// ---- extraction ---------------------------------------------------------------------------

namespace {

int component_of(ModeDirection d) {
  switch (d) {
    case ModeDirection::axial: return 0;
    case ModeDirection::chordwise: return 1;
    case ModeDirection::flapwise: return 2;
    case ModeDirection::torsion: return 3;
    default: return -1;
  }
}

/// Energy-like shares u, v, w, rho * rx over the span points.
std::array<double, 4> shares(const Eigen::MatrixXd& value, double rho) {
  std::array<double, 4> e{value.col(0).squaredNorm(), value.col(1).squaredNorm(), value.col(2).squaredNorm(),
                          rho * rho * value.col(3).squaredNorm()};
  const double sum = e[0] + e[1] + e[2] + e[3];
  for (double& x : e) x = sum > 0.0 ? x / sum : 0.0;
  return e;
}

ModeDirection dominant(const std::array<double, 4>& share) {
  const auto k = std::max_element(share.begin(), share.end()) - share.begin();
  if (share[static_cast<std::size_t>(k)] <= 0.0) return ModeDirection::skip;
  static constexpr ModeDirection map[] = {ModeDirection::axial, ModeDirection::chordwise, ModeDirection::flapwise,
                                          ModeDirection::torsion};
  return map[k];
}

class Extractor {
 public:
  Extractor(const FeModel& model, const ModeExtractionOptions& o) : model_(model), o_(o) {}

  ExtractedModes run() {
    check_options();
    modes_ = model_.modes();
    if (modes_.empty())
      throw InputError(fmt::format("{}: no modes with displacements; expected the mode shapes of a modal analysis "
                                   "(frd: *NODE FILE U in a *FREQUENCY step; Nastran: DISP = ALL)",
                                   model_.source),
                       model_.source);
    if (o_.count > 0) {
      if (static_cast<std::size_t>(o_.count) > modes_.size())
        throw InputError(fmt::format("{}: --count {} but the file has {} modes with displacements; expected at most {}",
                                     model_.source, o_.count, modes_.size(), modes_.size()),
                         model_.source);
      modes_.resize(static_cast<std::size_t>(o_.count));
    }
    for (const auto& [n, d] : o_.classification) {
      bool found = false;
      for (const FeStep* s : modes_) found = found || s->mode == n;
      if (!found)
        throw InputError(fmt::format("classification override for FE mode {}, which is not among the {} modes used; "
                                     "expected FE mode numbers of the file",
                                     n, modes_.size()));
    }
    rotations_ = modes_.front()->displacement.cols() == 6;

    // Usable nodes: coordinates and a finite displacement in every mode used.
    for (std::size_t i = 0; i < model_.nodes.size(); ++i) {
      bool ok = model_.nodes[i].x.allFinite();
      for (const FeStep* s : modes_) ok = ok && s->displacement.row(static_cast<Eigen::Index>(i)).allFinite();
      if (ok) usable_.push_back(static_cast<int>(i));
    }
    if (usable_.empty())
      throw InputError(fmt::format("{}: no node has coordinates and displacements in every mode", model_.source),
                       model_.source);
    xmin_ = xmax_ = model_.nodes[static_cast<std::size_t>(usable_.front())].x(0);
    for (int i : usable_) {
      xmin_ = std::min(xmin_, model_.nodes[static_cast<std::size_t>(i)].x(0));
      xmax_ = std::max(xmax_, model_.nodes[static_cast<std::size_t>(i)].x(0));
    }
    const double tol = 1e-6 * o_.length;
    for (double x : o_.points)
      if (x < xmin_ - 1e-3 * o_.length || x > xmax_ + 1e-3 * o_.length)
        throw InputError(fmt::format("{}: span point {} m is outside the FE model, whose nodes span X = {} .. {} m; "
                                     "expected the FE model frame of docs/fe.md (X spanwise from the root, in m)",
                                     model_.source, x, xmin_, xmax_),
                         model_.source);
    h_ = o_.h > 0.0 ? o_.h : o_.length / 50.0;
    planes_ = node_planes(model_, usable_, tol);
    layered_ = o_.slice <= 0.0 && is_layered(planes_.size(), usable_.size(), rotations_);
    slice_ = o_.slice > 0.0 ? o_.slice : h_;

    ExtractedModes out;
    out.length = o_.length;
    out.xi = o_.points;
    out.h = h_;
    out.slice = layered_ ? 0.0 : slice_;
    out.mesh = layered_ ? fmt::format("layered: {} node planes", planes_.size())
                        : fmt::format("slices of {} m", slice_);
    const std::size_t m = modes_.size(), np = o_.points.size();
    out.modes.resize(m);
    for (std::size_t k = 0; k < m; ++k) {
      ExtractedMode& e = out.modes[k];
      e.fe_mode = modes_[k]->mode;
      e.frequency_hz = modes_[k]->frequency_hz;
      e.value = e.d1 = e.d2 = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(np), 6);
    }
    for (std::size_t p = 0; p < np; ++p) point(p, out);
    rho_ = sections_ > 0 ? gyration_sum_ / sections_ : 0.0;
    if (!(rho_ > 0.0)) {  // beam elements: one node per section, no section extent
      rho_ = 0.05 * o_.length;
      out.notes.push_back(fmt::format("the sections have no extent (one node each, e.g. beam elements): the torsion "
                                      "share uses a radius of {} m (L/20); check the classification, --classify "
                                      "overrides it",
                                      rho_));
    }
    classify(out);
    resolve_pairs(out);
    for (ExtractedMode& e : out.modes) normalise(e);
    return out;
  }

 private:
  void check_options() const {
    if (!(o_.length > 0.0)) throw InputError(fmt::format("mode extraction: length {} m; expected > 0", o_.length));
    if (o_.points.size() < 4)
      throw InputError(fmt::format("mode extraction: {} span points; expected at least 4 (the tabulated modes' "
                                   "spline needs 4)",
                                   o_.points.size()));
    for (std::size_t i = 0; i < o_.points.size(); ++i) {
      const double x = o_.points[i];
      if (!(x >= 0.0 && x <= o_.length * (1.0 + 1e-9)) || (i > 0 && !(x > o_.points[i - 1])))
        throw InputError(fmt::format("mode extraction: span point {} m; expected strictly increasing points in "
                                     "[0, {}] m",
                                     x, o_.length));
    }
    if (o_.h < 0.0 || o_.slice < 0.0 || !std::isfinite(o_.h) || !std::isfinite(o_.slice))
      throw InputError(fmt::format("mode extraction: h = {} m, slice = {} m; expected numbers >= 0 (0 = automatic)",
                                   o_.h, o_.slice));
    // Steps far larger than the beam put the sections of a derivative (xi - h, xi, xi + h) or a
    // slice's nodes over most of the span: the derivatives come out 100 % off without a sign.
    const double step_limit = o_.length / 4.0;
    if (o_.h > step_limit)
      throw InputError(fmt::format("mode extraction: h (--h) = {} m is more than a quarter of the beam length {} m: "
                                   "the sections at xi - h, xi, xi + h would span over half the beam and the "
                                   "derivatives would be meaningless; expected h <= L/4 = {} m (0 = automatic, L/50)",
                                   o_.h, o_.length, step_limit));
    if (o_.slice > step_limit)
      throw InputError(fmt::format("mode extraction: slice (--slice) = {} m is more than a quarter of the beam length "
                                   "{} m: a section would take the nodes of a large part of the span; expected "
                                   "slice <= L/4 = {} m (0 = automatic)",
                                   o_.slice, o_.length, step_limit));
    if (!(o_.degenerate_tolerance >= 0.0))
      throw InputError("mode extraction: degenerate tolerance must be >= 0");
  }

  /// Index of the plane nearest to x among planes [lo, hi).
  std::optional<std::size_t> nearest_plane(double x, std::size_t lo, std::size_t hi) const {
    std::optional<std::size_t> best;
    for (std::size_t k = lo; k < hi && k < planes_.size(); ++k)
      if (!best || std::abs(planes_[k].x - x) < std::abs(planes_[*best].x - x)) best = k;
    return best;
  }

  /// The motion of every mode (6 x modes) of the section at s with the given nodes.
  Eigen::MatrixXd section(const std::vector<int>& nodes, double s, double xi) {
    Eigen::Matrix3Xd delta(3, static_cast<Eigen::Index>(nodes.size()));
    for (std::size_t k = 0; k < nodes.size(); ++k)
      delta.col(static_cast<Eigen::Index>(k)) =
          model_.nodes[static_cast<std::size_t>(nodes[k])].x - Eigen::Vector3d(s, 0.0, 0.0);
    std::optional<RigidSectionFit> fit;
    try {
      fit.emplace(delta, rotations_);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: span point xi = {} m: the section at X = {} m ({}): {}{}", model_.source, xi,
                                   s, layered_ ? "node plane" : fmt::format("slice +-{} m", slice_ / 2),
                                   e.what(), layered_ ? "" : "; widen --slice"),
                       model_.source);
    }
    gyration_sum_ += fit->radius_of_gyration();
    ++sections_;
    const int per = rotations_ ? 6 : 3;
    Eigen::MatrixXd result(6, static_cast<Eigen::Index>(modes_.size()));
    Eigen::MatrixXd phi(per, static_cast<Eigen::Index>(nodes.size()));
    for (std::size_t m = 0; m < modes_.size(); ++m) {
      for (std::size_t k = 0; k < nodes.size(); ++k)
        phi.col(static_cast<Eigen::Index>(k)) = modes_[m]->displacement.row(nodes[k]).head(per).transpose();
      result.col(static_cast<Eigen::Index>(m)) = fit->solve(phi);
    }
    return result;
  }

  /// Value, first and second derivative (6 x modes each).
  struct Motion {
    Eigen::MatrixXd value, d1, d2;
  };

  /// From sections at s (d: 6 x modes each) at x: eqs. 2.43-2.44 when there are three and x is
  /// the middle one, else the polynomial through them.
  Motion evaluate(const std::vector<double>& s, const std::vector<const Eigen::MatrixXd*>& d, double x) const {
    const Eigen::Index m = d[0]->cols();
    Motion r{Eigen::MatrixXd(6, m), Eigen::MatrixXd(6, m), Eigen::MatrixXd(6, m)};
    const bool centred = s.size() == 3 && std::abs(s[1] - x) <= 1e-12 * o_.length;
    std::vector<Vector6d> dm(s.size());
    for (Eigen::Index k = 0; k < m; ++k) {
      for (std::size_t i = 0; i < s.size(); ++i) dm[i] = d[i]->col(k);
      Vector6d v, d1, d2;
      if (centred) {  // eqs. 2.43 and 2.44 (corrected)
        v = dm[1];
        central_derivatives(dm[0], dm[1], dm[2], s[1] - s[0], s[2] - s[1], d1, d2);
      } else {
        polynomial_at(s, dm, x, v, d1, d2);
      }
      r.value.col(k) = v, r.d1.col(k) = d1, r.d2.col(k) = d2;
    }
    return r;
  }

  /// The planes for the estimate at plane j: j and the planes nearest to x -+ h on either side
  /// (eqs. 2.43-2.44); at an end, where one side is missing, j and the planes nearest to
  /// x +- h, 2h, 3h on the other side (a one-sided cubic, second-order d2 at the end).
  std::vector<std::size_t> stencil(std::size_t j) const {
    const std::size_t n = planes_.size();
    const double x = planes_[j].x;
    const auto below = j > 0 ? nearest_plane(x - h_, 0, j) : std::nullopt;
    const auto above = j + 1 < n ? nearest_plane(x + h_, j + 1, n) : std::nullopt;
    if (below && above) return {*below, j, *above};
    std::vector<std::size_t> out{j};
    const int dir = below ? -1 : 1;
    std::size_t last = j;
    for (int k = 1; k <= 3; ++k) {
      const std::size_t lo = dir > 0 ? last + 1 : 0, hi = dir > 0 ? n : last;
      const auto next = nearest_plane(x + dir * k * h_, lo, hi);
      if (!next) break;
      out.push_back(last = *next);
    }
    std::sort(out.begin(), out.end());
    return out;
  }

  Motion at_planes(const std::vector<std::size_t>& idx, double x, double xi) {
    std::vector<double> s;
    std::vector<const Eigen::MatrixXd*> d;
    for (std::size_t k = 0; k < idx.size(); ++k) {
      s.push_back(planes_[idx[k]].x);
      d.push_back(&cached(idx[k], xi));
    }
    return evaluate(s, d, x);
  }

  void point(std::size_t p, ExtractedModes& out) {
    const double xi = o_.points[p];
    Motion r;
    if (layered_) {
      // Sections on the node planes. On a plane j: eqs. 2.43-2.44 with the planes nearest to
      // xi -+ h. Between planes a < xi < b: value and d1 from the cubic through the four nearest
      // planes, d2 interpolated linearly between the estimates at a and b.
      const std::size_t n = planes_.size();
      const std::size_t j = *nearest_plane(xi, 0, n);
      // On a plane, or outside the planes (a root a little off X = 0 within the allowed 1e-3 L,
      // or beyond the last one): the nearest plane's stencil.
      const bool outside = xi < planes_.front().x || xi > planes_.back().x;
      if (std::abs(planes_[j].x - xi) <= 1e-9 * o_.length || n < 4 || outside) {
        r = at_planes(stencil(j), xi, xi);
      } else {
        const std::size_t a = planes_[j].x < xi ? j : j - 1;  // planes a < xi < a + 1
        const std::size_t first = std::min(a > 0 ? a - 1 : 0, n - 4);
        r = at_planes({first, first + 1, first + 2, first + 3}, xi, xi);
        const Motion ma = at_planes(stencil(a), planes_[a].x, xi), mb = at_planes(stencil(a + 1), planes_[a + 1].x, xi);
        const double t = (xi - planes_[a].x) / (planes_[a + 1].x - planes_[a].x);
        r.d2 = (1.0 - t) * ma.d2 + t * mb.d2;
      }
    } else {
      std::vector<double> s{xi - h_, xi, xi + h_};
      if (s[0] < xmin_ - 1e-9 * o_.length) s = {xi, xi + h_, xi + 2 * h_, xi + 3 * h_};
      else if (s[2] > xmax_ + 1e-9 * o_.length) s = {xi - 3 * h_, xi - 2 * h_, xi - h_, xi};
      std::vector<Eigen::MatrixXd> d(s.size());
      std::vector<const Eigen::MatrixXd*> dp;
      for (std::size_t k = 0; k < s.size(); ++k) {
        std::vector<int> nodes;
        for (int i : usable_)
          if (std::abs(model_.nodes[static_cast<std::size_t>(i)].x(0) - s[k]) <= 0.5 * slice_) nodes.push_back(i);
        d[k] = section(nodes, s[k], xi);
        dp.push_back(&d[k]);
      }
      r = evaluate(s, dp, xi);
    }
    for (std::size_t m = 0; m < modes_.size(); ++m) {
      ExtractedMode& e = out.modes[m];
      const Eigen::Index c = static_cast<Eigen::Index>(m), row = static_cast<Eigen::Index>(p);
      e.value.row(row) = r.value.col(c).transpose();
      e.d1.row(row) = r.d1.col(c).transpose();
      e.d2.row(row) = r.d2.col(c).transpose();
    }
  }

  const Eigen::MatrixXd& cached(std::size_t plane, double xi) {
    auto it = cache_.find(plane);
    if (it == cache_.end()) it = cache_.emplace(plane, section(planes_[plane].nodes, planes_[plane].x, xi)).first;
    return it->second;
  }

  void classify(ExtractedModes& out) const {
    for (ExtractedMode& e : out.modes) {
      e.share = shares(e.value, rho_);
      const auto o = o_.classification.find(e.fe_mode);
      e.overridden = o != o_.classification.end();
      e.direction = e.overridden ? o->second : dominant(e.share);
    }
  }

  /// Smallest-eigenvalue eigenvector of the 2 x 2 Gram matrix of one component of two modes.
  static Eigen::Vector2d null_combination(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    Eigen::Matrix2d g;
    g << a.dot(a), a.dot(b), a.dot(b), b.dot(b);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(g);
    return es.eigenvectors().col(0);
  }

  void resolve_pairs(ExtractedModes& out) const {
    const auto bending = [](const ExtractedMode& e) {
      return !e.overridden && (e.direction == ModeDirection::chordwise || e.direction == ModeDirection::flapwise);
    };
    for (std::size_t k = 0; k + 1 < out.modes.size(); ++k) {
      ExtractedMode& a = out.modes[k];
      ExtractedMode& b = out.modes[k + 1];
      const double fa = a.frequency_hz, fb = b.frequency_hz;
      if (!bending(a) || !bending(b) || !(std::abs(fa - fb) <= o_.degenerate_tolerance * std::max(std::abs(fa), std::abs(fb))))
        continue;
      const Eigen::Vector2d cw = null_combination(a.value.col(1), b.value.col(1));  // no v: the flapwise one
      const Eigen::Vector2d cv = null_combination(a.value.col(2), b.value.col(2));  // no w: the chordwise one
      const auto combine = [&](const Eigen::Vector2d& c, const Eigen::MatrixXd ExtractedMode::*field) {
        return Eigen::MatrixXd(c(0) * (a.*field) + c(1) * (b.*field));
      };
      ExtractedMode w = a, v = b;
      for (auto field : {&ExtractedMode::value, &ExtractedMode::d1, &ExtractedMode::d2}) {
        w.*field = combine(cw, field);
        v.*field = combine(cv, field);
      }
      double angle = std::atan2(cw(1), cw(0)) * 180.0 / std::numbers::pi;
      if (angle > 90.0) angle -= 180.0;
      if (angle <= -90.0) angle += 180.0;
      // The flapwise one takes the slot of the mode it is closer to.
      const bool w_first = std::abs(cw(0)) >= std::abs(cv(0));
      ExtractedMode& first = w_first ? w : v;
      ExtractedMode& second = w_first ? v : w;
      first.fe_mode = a.fe_mode, first.frequency_hz = fa;
      second.fe_mode = b.fe_mode, second.frequency_hz = fb;
      for (ExtractedMode* e : {&first, &second}) {
        e->share = shares(e->value, rho_);
        e->direction = dominant(e->share);
        e->pair_rotation_deg = angle;
      }
      first.pair_partner = b.fe_mode;
      second.pair_partner = a.fe_mode;
      out.notes.push_back(fmt::format("FE modes {} and {} ({} Hz, {} Hz): degenerate pair resolved into the section "
                                      "axes (rotated by {:.3f} deg): mode {} is {}, mode {} is {}",
                                      a.fe_mode, b.fe_mode, fa, fb, angle, first.fe_mode, to_string(first.direction),
                                      second.fe_mode, to_string(second.direction)));
      ExtractedMode fa_mode = std::move(first), fb_mode = std::move(second);
      a = std::move(fa_mode);
      b = std::move(fb_mode);
      ++k;
    }
  }

  static void normalise(ExtractedMode& e) {
    int c = component_of(e.direction);
    if (c < 0) c = component_of(dominant(e.share));
    if (c < 0) return;
    const Eigen::VectorXd col = e.value.col(c);
    Eigen::Index at = 0;
    const double peak = col.cwiseAbs().maxCoeff(&at);
    if (!(peak > 0.0)) return;
    const double tip = col(col.size() - 1);
    const double sign = std::abs(tip) >= 1e-3 * peak ? (tip > 0 ? 1.0 : -1.0) : (col(at) > 0 ? 1.0 : -1.0);
    e.scale = sign / peak;
    e.value *= e.scale;
    e.d1 *= e.scale;
    e.d2 *= e.scale;
  }

  const FeModel& model_;
  const ModeExtractionOptions& o_;
  std::vector<const FeStep*> modes_;
  std::vector<int> usable_;
  std::vector<Plane> planes_;
  std::map<std::size_t, Eigen::MatrixXd> cache_;
  bool rotations_ = false, layered_ = false;
  double xmin_ = 0.0, xmax_ = 0.0, h_ = 0.0, slice_ = 0.0, rho_ = 0.0, gyration_sum_ = 0.0;
  int sections_ = 0;
};



}  // namespace

ExtractedModes extract_modes(const FeModel& model, const ModeExtractionOptions& options) {
  if (!model.has_coordinates)
    throw InputError(fmt::format("{}: the FE results have no node coordinates; expected a model with coordinates "
                                 "(Nastran: run with ECHO = SORT or give the bulk data file with --geometry)",
                                 model.source),
                     model.source);
  return Extractor(model, options).run();
}

ModesFile modes_file(const ExtractedModes& modes, const std::string& description) {
  ModesFile f;
  f.comments.push_back("beamsense modes file (docs/file-formats.md), numerical shape functions extracted from FE modes");
  f.comments.push_back(fmt::format("(thesis sec. 2.5; docs/fe.md): {}, h = {} m; unit max |component of the direction|, "
                                   "positive at the tip",
                                   modes.mesh, modes.h));
  f.comments.insert(f.comments.end(), modes.notes.begin(), modes.notes.end());
  f.description = description;
  f.length = modes.length;
  f.xi = modes.xi;
  const auto column = [](const Eigen::MatrixXd& m, int c) {
    return std::vector<double>(m.col(c).data(), m.col(c).data() + m.rows());
  };
  for (const ExtractedMode& e : modes.modes) {
    const int c = component_of(e.direction);
    if (e.direction == ModeDirection::axial || e.direction == ModeDirection::skip || c < 0) {
      if (f.trailer.empty()) f.trailer.push_back("not written (axial or skipped):");
      f.trailer.push_back(fmt::format("  FE mode {} ({} Hz): {}", e.fe_mode, e.frequency_hz, to_string(e.direction)));
      continue;
    }
    ModesFileMode m;
    m.direction = e.direction;
    m.frequency_hz = e.frequency_hz;
    m.value = column(e.value, c);
    m.d1 = column(e.d1, c);
    m.d2 = column(e.d2, c);
    m.comment = fmt::format("FE mode {}: shares u {:.4f} v {:.4f} w {:.4f} torsion {:.4f} ({})", e.fe_mode, e.share[0],
                            e.share[1], e.share[2], e.share[3], e.overridden ? "set by the user" : "automatic");
    f.modes.push_back(std::move(m));
  }
  return f;
}

std::string modes_yaml(const ExtractedModes& modes, const std::string& description) {
  return modes_file_text(modes_file(modes, description));
}

void write_modes_yaml(const std::filesystem::path& path, const ExtractedModes& modes, const std::string& description) {
  write_modes_file(path, modes_file(modes, description));
}

}  // namespace beamsense
