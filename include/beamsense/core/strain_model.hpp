#pragma once
/// @file strain_model.hpp
/// The forward strain model shared by every strain generator and by the inverse's tests:
/// eq. 2.1 of the thesis for axial strain and gamma_k = g_k phi' + h_k . V for engineering shear
/// (CONVENTIONS.md; the transverse-shear term h . V is this project's, docs/method.md "Transverse
/// shear"). Signs: tension positive; a beam curving toward +Z compresses its +Z fibres.
#include <functional>

#include <Eigen/Core>

#include "beamsense/core/geometry.hpp"
#include "beamsense/core/sensors.hpp"

namespace beamsense {

/// The kinematic state of the elastic axis at one span position.
struct AxisState {
  double theta = 0.0;   ///< [rad] built-in twist
  double dtheta = 0.0;  ///< [rad/m] theta'
  double phi = 0.0;     ///< [rad] elastic twist
  double dphi = 0.0;    ///< [rad/m] phi'
  double du = 0.0;      ///< u' (axial stretch of the elastic axis)
  double dv = 0.0, dw = 0.0;    ///< v', w'
  double ddv = 0.0, ddw = 0.0;  ///< [1/m] v'', w''
  /// [N] transverse shear force in the section frame, V = int tau dA over the face whose outward
  /// normal is +xi (a tip force F along +Z gives V_zeta = F at theta + phi = 0).
  double shear_eta = 0.0, shear_zeta = 0.0;
};

/// Section-frame shear force from the bending field, V = R_b^T dM/dxi with M = -EI_global kappa
/// (docs/method.md "Transverse shear"): for b = theta + phi, omega = b' = theta' + phi',
///   V = -[EI R_b^T kappa' + omega K R_b^T kappa],  K = [[-2 EI_product, EI_eta - EI_zeta],
///                                                       [EI_eta - EI_zeta, 2 EI_product]],
/// kappa = (v'', w'') and kappa' = (v''', w''') in the global frame [1/m, 1/m^2];
/// R_b^T kappa = (c v'' + s w'', -s v'' + c w''). Returns (V_eta, V_zeta) [N].
void transverse_shear_force(const BendingStiffness& EI, double b, double omega, double ddv, double ddw,
                            double dddv, double dddw, double& V_eta, double& V_zeta);

/// Eq. 2.1: eps = u' + (v'^2 + w'^2)/2 + (eta^2 + zeta^2)(theta' phi' + phi'^2/2)
///              - v''[eta cos b - zeta sin b] - w''[eta sin b + zeta cos b],  b = theta + phi.
double axial_strain(const SectionPoint& p, const AxisState& s);

/// Engineering shear strain along the sensor's tangent: gamma = g phi' + h_eta V_eta + h_zeta V_zeta
/// (CONVENTIONS.md: eq. 2.10 without its factor 1/2; the h terms are zero unless the section
/// analysis gave them).
double shear_strain(const SectionPoint& p, const AxisState& s);

/// Fills `channels` (size layout.channel_count(), canonical order) with the strains of
/// every sensor, the axis state at each station given by `state(xi)`.
void layout_strains(const SensorLayout& layout, const std::function<AxisState(double)>& state,
                    Eigen::Ref<Eigen::VectorXd> channels);

}  // namespace beamsense
