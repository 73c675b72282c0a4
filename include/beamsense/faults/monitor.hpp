#pragma once
/// @file monitor.hpp
/// Layer faults: sensor fault detection, isolation and reconfiguration (issue 10,
/// docs/faults.md). The layout's analytical redundancy is the solve's stage residuals
/// (Workspace::residual: torsion, per-station axial and curvature fits). For the current
/// exclusion plan the monitor precomputes their covariance C = M diag(sigma^2) M^T from the
/// linear stage maps M (core/exclusion.hpp) and a whitening L (L L^T = C^+, rank r). Per frame:
///   e~ = L^T e (r),  chi2 = |e~|^2 (chi-square, r dof),  u_j = (M^T L e~)_j / sqrt(c_j),
/// c_j = |row j of M^T L|^2: u_j ~ N(0, 1) on healthy data and its mean moves by
/// b sqrt(c_j) for a bias b on channel j (the generalised likelihood ratio of a fault in
/// channel j's direction). Sequential tests per channel: a two-sided CUSUM on u_j clipped to
/// +-clip (a spike adds at most clip - k), a CUSUM on min(d_j^2, variance_clip) - 1 with
/// d_j = (u_j - u_j,previous) / sqrt(2) (noise increase; a bias cancels out of d), bit-identical
/// repeats (stuck), and NaN/Inf/implausible readings (dropout).
/// Isolation: the channel whose statistic crossed its threshold and leads every other by
/// isolation_margin; it is left out (its precomputed plan), the tests restart on the new
/// plan, and it is restored after restore_frames consistent frames (its deletion residual,
/// the reading minus its prediction from the others, within restore_threshold sigma).
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "beamsense/core/enum_names.hpp"
#include "beamsense/core/model.hpp"
#include "beamsense/core/solve.hpp"

namespace beamsense {

/// Options fixed when the monitor is created (config `faults:`, docs/config.md).
struct FaultOptions {
  /// Noise standard deviation of each channel [strain], canonical order; empty: every axial
  /// channel sigma_axial, every shear channel sigma_shear.
  std::vector<double> sigma;
  double sigma_axial = 2e-6;
  double sigma_shear = 2e-6;
  double cusum_drift = 0.5;         ///< k, whitened units per frame
  double cusum_threshold = 20.0;    ///< h of the mean CUSUM
  double clip = 5.0;                ///< |u| limit before the mean CUSUM
  double variance_drift = 1.0;      ///< allowance of the variance CUSUM
  double variance_threshold = 50.0; ///< its threshold
  double variance_clip = 9.0;       ///< d^2 limit before the variance CUSUM (a spike adds at most 2 (9 - 2))
  double isolation_margin = 0.25;   ///< lead over the next channel, as a fraction of the threshold
  int stuck_frames = 50;            ///< bit-identical readings in a row: stuck
  int restore_frames = 500;         ///< consistent frames in a row before a channel is restored
  double restore_threshold = 3.0;   ///< |deletion residual| / sigma limit of a consistent frame
};

enum class FaultEventKind { detected, isolated, restored };
inline constexpr EnumNameTable<FaultEventKind, 3> kFaultEventNames{
    {{FaultEventKind::detected, "detected"}, {FaultEventKind::isolated, "isolated"},
     {FaultEventKind::restored, "restored"}}};

/// Which test fired.
enum class FaultCause { bias, variance, stuck, dropout, consistent };
inline constexpr EnumNameTable<FaultCause, 5> kFaultCauseNames{
    {{FaultCause::bias, "bias"}, {FaultCause::variance, "variance"}, {FaultCause::stuck, "stuck"},
     {FaultCause::dropout, "dropout"}, {FaultCause::consistent, "consistent"}}};

struct FaultEvent {
  double time = 0.0;
  int channel = -1;            ///< canonical index
  FaultEventKind kind = FaultEventKind::detected;
  FaultCause cause = FaultCause::bias;
  /// The test's value: the CUSUM (bias, variance), the repeat count (stuck), the reading
  /// (dropout: NaN, Inf or the implausible value), the consistent frames (restored).
  double statistic = 0.0;
};

/// Per-channel state, for /stats and the live view.
enum class ChannelHealth { ok, suspect, excluded };

class FaultMonitor {
 public:
  /// Precomputes the parity of the all-channel plan and of every plan of
  /// model.exclusion_plans. The model must outlive the monitor.
  /// @throws InputError for a sigma list of the wrong size, a sigma <= 0, or a threshold,
  /// drift, clip or frame count that is not positive
  FaultMonitor(const Model& model, FaultOptions options);
  ~FaultMonitor();
  FaultMonitor(FaultMonitor&&) noexcept;
  FaultMonitor& operator=(FaultMonitor&&) noexcept;

  /// One frame: the solve with the current exclusions (and any new dropout), then the tests.
  /// No allocation, no exception. The events of this frame are in events().
  const SolveSummary& process(Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& channels,
                              double time) noexcept;

  std::span<const FaultEvent> events() const noexcept { return {events_.data(), events_.size()}; }
  /// Channels left out now (sorted canonical indices).
  std::span<const int> excluded() const noexcept { return {excluded_.data(), excluded_.size()}; }
  /// An isolation or restore needs a plan that is not built yet (two faults at different
  /// sensors): call reconfigure() between frames; until then the previous plan is kept.
  bool needs_reconfiguration() const noexcept { return !pending_.empty(); }
  /// Builds the pending plan and its parity (allocates: not on the frame path).
  void reconfigure();

  double chi_square() const noexcept { return chi2_; }
  int degrees_of_freedom() const noexcept;
  /// Each channel's largest statistic over its threshold (>= 1: fired), 0 when excluded.
  const Eigen::VectorXd& normalised_statistic() const noexcept { return norm_stat_; }
  ChannelHealth health(int channel) const noexcept;
  /// Whether a bias on `channel` moves the residuals at all under the current plan (c_j > 0).
  bool detectable(int channel) const noexcept;
  const FaultOptions& options() const noexcept { return options_; }
  const Eigen::VectorXd& sigma() const noexcept { return sigma_; }

  struct Parity;  ///< the precomputed matrices of one plan (src/faults/monitor.cpp)

 private:
  struct Entry;
  const Entry* find(std::span<const int> excluded) const noexcept;
  void switch_to(const Entry* entry) noexcept;
  void set_excluded(std::span<const int> excluded) noexcept;
  void push(double time, int channel, FaultEventKind kind, FaultCause cause, double statistic) noexcept;
  void reset_tests() noexcept;

  const Model* model_;
  FaultOptions options_;
  Eigen::VectorXd sigma_;
  std::vector<std::unique_ptr<Entry>> entries_;
  const Entry* current_ = nullptr;
  std::vector<int> excluded_, pending_, scratch_;
  std::vector<FaultEvent> events_;
  Eigen::VectorXd whitened_, z_, clean_;
  Eigen::VectorXd s_plus_, s_minus_, v_, norm_stat_, last_, last_u_;
  std::vector<int> stuck_, consistent_;
  bool episode_ = false;
  double chi2_ = 0.0;
};

/// Parity of one plan, for the fault study: M^T W M (n x n; W = C^+), its rank and per
/// channel c_j = (M^T W M)_jj, plus, for left-out channels, the prediction rows and sigmas.
struct ParityMatrices {
  Eigen::MatrixXd Q;          ///< M^T C^+ M
  int rank = 0;
  Eigen::VectorXd c;          ///< diag(Q)
};
/// @throws InputError as FaultMonitor's constructor
ParityMatrices parity_matrices(const Model& model, const ExclusionPlan* plan, const Eigen::VectorXd& sigma);
/// The per-channel sigma the options give (FaultOptions::sigma, or sigma_axial/sigma_shear).
/// @throws InputError as FaultMonitor's constructor
Eigen::VectorXd channel_noise_sigma(const Model& model, const FaultOptions& options);

}  // namespace beamsense
