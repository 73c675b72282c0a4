#pragma once
/// @file fault_study.hpp
/// Layer study: which channel faults the layout can detect and isolate, and what losing
/// channels costs (issue 10, `beamsense study faults`, docs/faults.md). From the model alone
/// (parity of the linear stage maps, core/exclusion.hpp) and the uncertainty propagation at
/// the study load's strains:
///  - detectable: a bias on the channel moves the stage residuals (c_j sigma_j^2 > 1e-6:
///    more than 1e-3 of its own noise in the whitened residuals);
///  - isolable: detectable, and no other channel's whitened signature is parallel to it
///    (|cos| < 0.99), so the monitor's statistics can tell them apart;
///  - a pair (i, j): i lost first, then j judged on the plan without i (the monitor
///    isolates one channel at a time);
///  - error growth: the largest ratio, over the model's points and v, w, phi, of the
///    predicted shape standard deviation without the lost channels to that with all;
///  - load error: the noise-free error at the study load without them (fewer modes, a
///    station left out), beside that with all channels.
#include <string>
#include <vector>

#include "beamsense/faults/monitor.hpp"
#include "beamsense/io/config.hpp"
#include "beamsense/study/study.hpp"
#include "beamsense/study/tables.hpp"

namespace beamsense {

struct FaultStudyRow {
  std::vector<int> lost;       ///< canonical channel indices (1 or 2)
  bool detectable = false;
  bool isolable = false;
  int dropped_modes = 0;       ///< modes the reconfigured model had to drop
  double error_growth = 1.0;   ///< predicted shape std, lost / all (max over points and v, w, phi)
  /// Noise-free error at the study load without the lost channels: max over the points and
  /// v, w, phi of |x - x_ref| / max |x_ref| along the span (fraction). Dropped modes show here.
  double load_error = 0.0;
  std::string note;            ///< the plan's note
};

struct FaultStudy {
  std::vector<std::string> names;   ///< canonical channel names
  int degrees_of_freedom = 0;       ///< rank of the residual covariance (all channels)
  double load_error = 0.0;          ///< FaultStudyRow::load_error with all channels
  std::vector<FaultStudyRow> single;
  std::vector<FaultStudyRow> pairs; ///< every unordered pair (i < j), i lost first
  /// Where the layout has no redundancy, and what to add (one line per finding).
  std::vector<std::string> advice;
};

/// @param pairs also every pair of channels (n (n - 1) / 2 plans)
/// @throws InputError (no material, bad fault options)
FaultStudy study_faults(const Config& config, const Model& model, const FaultOptions& options,
                        const StudyCase& study_case, bool pairs = true);

/// The rows as a table (study/tables.hpp): lost, detectable, isolable, dropped_modes,
/// error_growth, load_error [%], note; singles first, then the pairs.
Table to_table(const FaultStudy& study);

}  // namespace beamsense
