#include "beamsense/core/strain_model.hpp"

#include <cmath>

namespace beamsense {

double axial_strain(const SectionPoint& p, const AxisState& s) {
  const double b = s.theta + s.phi;
  const double cb = std::cos(b), sb = std::sin(b);
  const double r2 = p.eta * p.eta + p.zeta * p.zeta;
  return s.du + 0.5 * (s.dv * s.dv + s.dw * s.dw) + r2 * (s.dtheta * s.dphi + 0.5 * s.dphi * s.dphi) -
         s.ddv * (p.eta * cb - p.zeta * sb) - s.ddw * (p.eta * sb + p.zeta * cb);
}

double shear_strain(const SectionPoint& p, const AxisState& s) {
  return p.g * s.dphi + p.h_eta * s.shear_eta + p.h_zeta * s.shear_zeta;
}

void transverse_shear_force(const BendingStiffness& EI, double b, double omega, double ddv, double ddw,
                            double dddv, double dddw, double& V_eta, double& V_zeta) {
  const double c = std::cos(b), s = std::sin(b);
  const double a_eta = c * ddv + s * ddw, a_zeta = -s * ddv + c * ddw;      // R_b^T kappa
  const double d_eta = c * dddv + s * dddw, d_zeta = -s * dddv + c * dddw;  // R_b^T kappa'
  const double diff = EI.eta - EI.zeta;
  V_eta = -(EI.eta * d_eta + EI.product * d_zeta + omega * (-2.0 * EI.product * a_eta + diff * a_zeta));
  V_zeta = -(EI.product * d_eta + EI.zeta * d_zeta + omega * (diff * a_eta + 2.0 * EI.product * a_zeta));
}

void layout_strains(const SensorLayout& layout, const std::function<AxisState(double)>& state,
                    Eigen::Ref<Eigen::VectorXd> channels) {
  Eigen::Index c = 0;
  for (const Station& st : layout.stations) {
    const AxisState s = state(st.xi);
    for (const Sensor& sensor : st.sensors) {
      channels[c++] = axial_strain(sensor.point, s);
      if (sensor.has_shear()) channels[c++] = shear_strain(sensor.point, s);
    }
  }
}

}  // namespace beamsense
