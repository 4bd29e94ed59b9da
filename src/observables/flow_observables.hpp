// Scalar rheology per flow type (paper table 1; MODEL.md):
//   shear:    eta = sigma_xy / g,             A = A_xy,          Tr_N = 1
//   planar:   eta = (sigma_yy - sigma_xx)/g,  A = A_yy - A_xx,   Tr_N = 4
//   uniaxial: eta = (sigma_zz - sigma_xx)/g,  A = A_zz - A_xx,   Tr_N = 3
//   biaxial:  eta = (sigma_xx - sigma_zz)/g,  A = A_xx - A_zz,   Tr_N = 6
//   general (any traceless gradient): eta = (sigma : E) / abs(E)^2, the viscosity of the
//            Newtonian fluid that dissipates the same power (abs(E)^2 = 2 E:E), Tr_N = 1
// plus N1 = s_xx - s_yy, N2 = s_yy - s_zz and P = -tr(sigma)/3.
#pragma once

#include <optional>
#include <string>

#include "core/vec3.hpp"

namespace rheodem {

enum class FlowKind { shear, planar, uniaxial, biaxial, general };

std::optional<FlowKind> flow_kind(const std::string& name);
const char* flow_name(FlowKind k);
// The velocity gradient per unit rate of a named flow (general flows give their own).
Mat3 preset_gradient(FlowKind k);

// The scalar stress (or fabric) component that defines the viscosity of a flow;
// for a general flow the projection tensor : E / abs(E) (E the imposed rate of strain).
double scalar_component(FlowKind k, const Mat3& tensor, const Mat3& strain_rate);
// Trouton's ratio of a Newtonian fluid for this flow.
double newtonian_trouton(FlowKind k);

struct FlowObservables {
  double viscosity = 0.0;  // eta / eta_f
  double n1 = 0.0;
  double n2 = 0.0;
  double pressure = 0.0;
};

FlowObservables flow_observables(FlowKind k, const Mat3& sigma, const Mat3& strain_rate,
                                 double rate, double eta_f);

}  // namespace rheodem
