#include "beamsense/faults/monitor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include "beamsense/core/error.hpp"
#include "beamsense/core/exclusion.hpp"

namespace beamsense {

/// The monitor's matrices for one plan (see monitor.hpp for the equations).
struct FaultMonitor::Parity {
  Eigen::MatrixXd Lt;            ///< (r x n_residuals) whitening
  Eigen::MatrixXd G;             ///< (n x r) M^T L
  Eigen::VectorXd inv_sqrt_c;    ///< 1 / sqrt(c_j), 0 where channel j is undetectable or left out
  Eigen::MatrixXd predict;       ///< (left-out x n) prediction of each left-out channel
  Eigen::VectorXd predict_sigma; ///< sigma of reading minus prediction
};

struct FaultMonitor::Entry {
  std::vector<int> excluded;
  const ExclusionPlan* plan = nullptr;  ///< nullptr: all channels
  std::unique_ptr<ExclusionPlan> own;   ///< plans the model does not precompute
  Parity parity;
};

namespace {

/// L with L L^T = C^+ for C = M diag(sigma^2) M^T, from the eigenvalues above 1e-10 of the largest.
Eigen::MatrixXd whitening(const Eigen::MatrixXd& M, const Eigen::VectorXd& sigma) {
  const Eigen::MatrixXd Ms = M * sigma.asDiagonal();
  const Eigen::MatrixXd C = Ms * Ms.transpose();
  if (C.size() == 0) return Eigen::MatrixXd::Zero(M.rows(), 0);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(C);
  const Eigen::VectorXd& l = eig.eigenvalues();
  const double lmax = l.size() ? l.maxCoeff() : 0.0;
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < l.size(); ++i)
    if (lmax > 0.0 && l[i] > 1e-10 * lmax) keep.push_back(i);
  Eigen::MatrixXd L(M.rows(), static_cast<Eigen::Index>(keep.size()));
  for (std::size_t k = 0; k < keep.size(); ++k)
    L.col(static_cast<Eigen::Index>(k)) = eig.eigenvectors().col(keep[k]) / std::sqrt(l[keep[k]]);
  return L;
}

/// The parity of the plan that leaves out `excluded` (sorted; nullptr plan: none).
FaultMonitor::Parity build_parity(const Model& m, const ExclusionPlan* plan, const std::vector<int>& excluded,
                                  const Eigen::VectorXd& sigma) {
  const int n = m.n_channels;
  const StageMaps maps = linear_stage_maps(m, plan);
  const Eigen::MatrixXd L = whitening(maps.residual, sigma);
  FaultMonitor::Parity p;
  p.Lt = L.transpose();
  p.G = maps.residual.transpose() * L;
  p.inv_sqrt_c = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) {
    const double c = p.G.row(j).squaredNorm();
    // Undetectable: a bias moves the whitened residuals by less than 1e-3 of its own noise.
    if (c * sigma[j] * sigma[j] > 1e-6) p.inv_sqrt_c[j] = 1.0 / std::sqrt(c);
  }
  const auto k = static_cast<Eigen::Index>(excluded.size());
  p.predict.resize(k, n);
  p.predict_sigma.resize(k);
  for (Eigen::Index i = 0; i < k; ++i) {
    const int j = excluded[static_cast<std::size_t>(i)];
    p.predict.row(i) = maps.fitted.row(j);
    p.predict_sigma[i] = std::sqrt(sigma[j] * sigma[j] + maps.fitted.row(j).cwiseProduct(sigma.transpose()).squaredNorm());
  }
  return p;
}

}  // namespace

Eigen::VectorXd channel_noise_sigma(const Model& m, const FaultOptions& o) {
  Eigen::VectorXd s(m.n_channels);
  if (!o.sigma.empty()) {
    if (static_cast<int>(o.sigma.size()) != m.n_channels)
      throw InputError(fmt::format("faults: sigma lists {} values; the layout has {} channels", o.sigma.size(),
                                   m.n_channels));
    for (int c = 0; c < m.n_channels; ++c) s[c] = o.sigma[static_cast<std::size_t>(c)];
  } else {
    const std::vector<Channel> channels = m.layout.channels();
    for (int c = 0; c < m.n_channels; ++c) s[c] = channels[static_cast<std::size_t>(c)].shear ? o.sigma_shear : o.sigma_axial;
  }
  const auto names = m.layout.channel_names();
  for (int c = 0; c < m.n_channels; ++c)
    if (!(s[c] > 0.0) || !std::isfinite(s[c]))
      throw InputError(fmt::format("faults: the noise sigma of channel {} must be a positive strain, got {}",
                                   names[static_cast<std::size_t>(c)], s[c]));
  return s;
}

ParityMatrices parity_matrices(const Model& m, const ExclusionPlan* plan, const Eigen::VectorXd& sigma) {
  const StageMaps maps = linear_stage_maps(m, plan);
  const Eigen::MatrixXd L = whitening(maps.residual, sigma);
  const Eigen::MatrixXd G = maps.residual.transpose() * L;
  ParityMatrices p;
  p.Q = G * G.transpose();
  p.rank = static_cast<int>(L.cols());
  p.c = p.Q.diagonal();
  return p;
}

FaultMonitor::FaultMonitor(const Model& model, FaultOptions options)
    : model_(&model), options_(std::move(options)) {
  const FaultOptions& o = options_;
  for (auto [value, name] : {std::pair{o.cusum_drift, "cusum_drift"}, {o.cusum_threshold, "cusum_threshold"},
                             {o.clip, "clip"}, {o.variance_drift, "variance_drift"},
                             {o.variance_threshold, "variance_threshold"}, {o.variance_clip, "variance_clip"},
                             {o.isolation_margin, "isolation_margin"}, {o.restore_threshold, "restore_threshold"}})
    if (!(value > 0.0) || !std::isfinite(value))
      throw InputError(fmt::format("faults: {} must be a positive number, got {}", name, value));
  if (o.stuck_frames < 2) throw InputError(fmt::format("faults: stuck_frames must be >= 2, got {}", o.stuck_frames));
  if (o.restore_frames < 1) throw InputError(fmt::format("faults: restore_frames must be >= 1, got {}", o.restore_frames));
  sigma_ = channel_noise_sigma(model, o);

  const int n = model.n_channels;
  auto add = [&](std::vector<int> excluded, const ExclusionPlan* plan) {
    auto e = std::make_unique<Entry>();
    e->excluded = std::move(excluded);
    e->plan = plan;
    e->parity = build_parity(model, plan, e->excluded, sigma_);
    entries_.push_back(std::move(e));
  };
  add({}, nullptr);
  for (const ExclusionPlan& p : model.exclusion_plans) add(p.excluded, &p);
  current_ = entries_.front().get();

  excluded_.reserve(static_cast<std::size_t>(n));
  pending_.reserve(static_cast<std::size_t>(n));
  scratch_.reserve(static_cast<std::size_t>(n));
  events_.reserve(static_cast<std::size_t>(4 * n + 4));
  whitened_ = Eigen::VectorXd::Zero(model.n_residuals);
  z_ = clean_ = Eigen::VectorXd::Zero(n);
  s_plus_ = s_minus_ = v_ = norm_stat_ = Eigen::VectorXd::Zero(n);
  last_u_ = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
  last_ = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
  stuck_.assign(static_cast<std::size_t>(n), 0);
  consistent_.assign(static_cast<std::size_t>(n), 0);
}

FaultMonitor::~FaultMonitor() = default;
FaultMonitor::FaultMonitor(FaultMonitor&&) noexcept = default;
FaultMonitor& FaultMonitor::operator=(FaultMonitor&&) noexcept = default;

int FaultMonitor::degrees_of_freedom() const noexcept { return static_cast<int>(current_->parity.Lt.rows()); }

ChannelHealth FaultMonitor::health(int c) const noexcept {
  if (std::binary_search(excluded_.begin(), excluded_.end(), c)) return ChannelHealth::excluded;
  return norm_stat_[c] >= 0.5 ? ChannelHealth::suspect : ChannelHealth::ok;
}

bool FaultMonitor::detectable(int c) const noexcept { return current_->parity.inv_sqrt_c[c] > 0.0; }

const FaultMonitor::Entry* FaultMonitor::find(std::span<const int> excluded) const noexcept {
  for (const auto& e : entries_)
    if (e->excluded.size() == excluded.size() && std::equal(excluded.begin(), excluded.end(), e->excluded.begin()))
      return e.get();
  return nullptr;
}

void FaultMonitor::push(double time, int channel, FaultEventKind kind, FaultCause cause, double statistic) noexcept {
  if (events_.size() < events_.capacity()) events_.push_back({time, channel, kind, cause, statistic});
}

void FaultMonitor::reset_tests() noexcept {
  s_plus_.setZero();
  s_minus_.setZero();
  v_.setZero();
  last_u_.setConstant(std::numeric_limits<double>::quiet_NaN());
  norm_stat_.setZero();
  episode_ = false;
}

void FaultMonitor::switch_to(const Entry* entry) noexcept {
  current_ = entry;
  excluded_.assign(entry->excluded.begin(), entry->excluded.end());  // within capacity
  pending_.clear();
  reset_tests();
}

void FaultMonitor::set_excluded(std::span<const int> excluded) noexcept {
  if (const Entry* e = find(excluded)) {
    switch_to(e);
    return;
  }
  pending_.assign(excluded.begin(), excluded.end());  // reconfigure() builds it
}

void FaultMonitor::reconfigure() {
  if (pending_.empty()) return;
  auto e = std::make_unique<Entry>();
  e->own = std::make_unique<ExclusionPlan>(make_exclusion_plan(*model_, pending_));
  e->plan = e->own.get();
  e->excluded = e->own->excluded;
  e->parity = build_parity(*model_, e->plan, e->excluded, sigma_);
  entries_.push_back(std::move(e));
  switch_to(entries_.back().get());
}

const SolveSummary& FaultMonitor::process(Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& ch,
                                          double time) noexcept {
  const Model& m = *model_;
  const int n = m.n_channels;
  events_.clear();
  if (ch.size() != n) {
    solve(m, ws, ch, time, current_->plan);  // reports wrong_size
    return ws.summary;
  }

  // ---- dropouts and stuck channels: left out at once --------------------------------
  scratch_.assign(excluded_.begin(), excluded_.end());
  bool changed = false;
  for (int c = 0; c < n; ++c) {
    if (std::binary_search(excluded_.begin(), excluded_.end(), c)) continue;
    const double y = ch[c];
    const bool failed = !std::isfinite(y) || std::abs(y) > m.options.max_abs_strain;
    stuck_[static_cast<std::size_t>(c)] = (y == last_[c]) ? stuck_[static_cast<std::size_t>(c)] + 1 : 0;
    last_[c] = y;
    const bool stuck = stuck_[static_cast<std::size_t>(c)] + 1 >= options_.stuck_frames;
    if (!failed && !stuck) continue;
    const FaultCause cause = failed ? FaultCause::dropout : FaultCause::stuck;
    const double stat = failed ? y : static_cast<double>(stuck_[static_cast<std::size_t>(c)] + 1);
    push(time, c, FaultEventKind::detected, cause, stat);
    push(time, c, FaultEventKind::isolated, cause, stat);
    scratch_.insert(std::upper_bound(scratch_.begin(), scratch_.end(), c), c);  // within capacity
    consistent_[static_cast<std::size_t>(c)] = 0;
    changed = true;
  }
  if (changed) set_excluded(scratch_);

  // The solve covers a new dropout with a model plan when the monitor's own is pending.
  solve(m, ws, ch, time, current_->plan);
  const SolveSummary& sum = ws.summary;
  if (!sum.ok()) return sum;
  const Entry* used = current_;
  if (sum.plan != current_->plan) {
    for (const auto& e : entries_)
      if (e->plan == sum.plan) used = e.get();
  }
  const Parity& P = used->parity;

  // ---- parity and the sequential tests --------------------------------------------------
  const auto r = P.Lt.rows();
  if (r > 0) {
    whitened_.head(r).noalias() = P.Lt * ws.residual;
    chi2_ = whitened_.head(r).squaredNorm();
    z_.noalias() = P.G * whitened_.head(r);
  } else {
    chi2_ = 0.0;
    z_.setZero();
  }
  const FaultOptions& o = options_;
  int top = -1;
  double top_stat = 0.0, second = 0.0;
  FaultCause top_cause = FaultCause::bias;
  double top_raw = 0.0;
  for (int j = 0; j < n; ++j) {
    if (P.inv_sqrt_c[j] == 0.0) {
      norm_stat_[j] = 0.0;
      continue;
    }
    const double raw = z_[j] * P.inv_sqrt_c[j];
    const double u = std::clamp(raw, -o.clip, o.clip);
    s_plus_[j] = std::max(0.0, s_plus_[j] + u - o.cusum_drift);
    s_minus_[j] = std::max(0.0, s_minus_[j] - u - o.cusum_drift);
    // The variance test on frame-to-frame differences (unit variance on healthy data): a
    // bias or a slow drift cancels out of them, a noise increase does not.
    const double d2 = std::isfinite(last_u_[j]) ? 0.5 * (raw - last_u_[j]) * (raw - last_u_[j]) : 1.0;
    last_u_[j] = raw;
    v_[j] = std::max(0.0, v_[j] + std::min(d2, o.variance_clip) - 1.0 - o.variance_drift);
    const double mean_stat = std::max(s_plus_[j], s_minus_[j]) / o.cusum_threshold;
    const double var_stat = v_[j] / o.variance_threshold;
    const double stat = std::max(mean_stat, var_stat);
    norm_stat_[j] = stat;
    if (stat > top_stat) {
      second = top_stat;
      top_stat = stat;
      top = j;
      top_cause = mean_stat >= var_stat ? FaultCause::bias : FaultCause::variance;
      top_raw = mean_stat >= var_stat ? std::max(s_plus_[j], s_minus_[j]) : v_[j];
    } else {
      second = std::max(second, stat);
    }
  }
  if (top >= 0 && top_stat >= 1.0) {
    if (!episode_) {
      episode_ = true;
      push(time, top, FaultEventKind::detected, top_cause, top_raw);
    }
    if (top_stat - second >= o.isolation_margin && pending_.empty()) {
      push(time, top, FaultEventKind::isolated, top_cause, top_raw);
      scratch_.assign(excluded_.begin(), excluded_.end());
      scratch_.insert(std::upper_bound(scratch_.begin(), scratch_.end(), top), top);
      consistent_[static_cast<std::size_t>(top)] = 0;
      set_excluded(scratch_);
    }
  } else if (episode_ && top_stat < 0.5) {
    episode_ = false;  // a transient: re-arm the detection
  }

  // ---- restore: left-out channels whose reading agrees with the others again ---------------
  if (!excluded_.empty() && pending_.empty() && current_ == used) {
    for (int c = 0; c < n; ++c) clean_[c] = std::isfinite(ch[c]) ? ch[c] : 0.0;
    for (std::size_t i = 0; i < excluded_.size(); ++i) clean_[excluded_[i]] = 0.0;
    int restore = -1;
    for (std::size_t i = 0; i < excluded_.size(); ++i) {
      const int c = excluded_[i];
      const double y = ch[c];
      const bool moved = y != last_[c];
      last_[c] = y;
      const bool plausible = std::isfinite(y) && std::abs(y) <= m.options.max_abs_strain;
      const auto ii = static_cast<Eigen::Index>(i);
      const double d = plausible ? (y - P.predict.row(ii).dot(clean_)) / P.predict_sigma[ii] : INFINITY;
      int& count = consistent_[static_cast<std::size_t>(c)];
      count = (plausible && moved && std::abs(d) < o.restore_threshold) ? count + 1 : 0;
      if (count >= o.restore_frames && restore < 0) restore = c;
    }
    if (restore >= 0) {
      push(time, restore, FaultEventKind::restored, FaultCause::consistent,
           static_cast<double>(consistent_[static_cast<std::size_t>(restore)]));
      consistent_[static_cast<std::size_t>(restore)] = 0;
      stuck_[static_cast<std::size_t>(restore)] = 0;
      scratch_.assign(excluded_.begin(), excluded_.end());
      scratch_.erase(std::find(scratch_.begin(), scratch_.end(), restore));
      set_excluded(scratch_);
    }
  }
  for (int c : excluded_) norm_stat_[c] = 0.0;
  return sum;
}

}  // namespace beamsense
