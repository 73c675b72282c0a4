#pragma once
/// @file exclusion.hpp
/// Layer core: solving without some channels (issue 10, docs/faults.md). An ExclusionPlan
/// (model.hpp) holds the pseudo-inverses of the three problems with those channels left out;
/// the model precomputes the plans of every single channel, every rosette and every station,
/// and make_exclusion_plan builds any other outside the frame path.
#include <span>
#include <vector>

#include <Eigen/Core>

#include "beamsense/core/model.hpp"

namespace beamsense {

/// The plan that leaves out `excluded` (canonical channel indices, any order, repeats
/// allowed). Allocates; never call it per frame.
/// @throws InputError for an index outside [0, n_channels)
ExclusionPlan make_exclusion_plan(const Model& model, std::vector<int> excluded);

/// The plans build_model precomputes: each channel alone, then the two channels of each
/// rosette, then each station's channels.
std::vector<ExclusionPlan> standard_exclusion_plans(const Model& model);

/// The precomputed plan (model.exclusion_plans) whose excluded set is `excluded` (sorted,
/// unique), or nullptr. No allocation.
const ExclusionPlan* find_exclusion_plan(const Model& model, std::span<const int> excluded) noexcept;

/// The solve's stages as linear maps of the channels, at zero elastic deformation (built-in
/// twist kept; phi'^2 and the rotation by phi dropped): residual = M y (Workspace::residual's
/// layout, Model::n_residuals x n_channels) and the fitted readings yhat = Y y (n_channels x
/// n_channels; for a left-out channel its prediction from the others). The fault monitor's
/// parity and the fault study are built on them. `plan` nullptr: all channels.
struct StageMaps {
  Eigen::MatrixXd residual;  ///< M
  Eigen::MatrixXd fitted;    ///< Y
};
StageMaps linear_stage_maps(const Model& model, const ExclusionPlan* plan);

}  // namespace beamsense
