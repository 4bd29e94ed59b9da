#include "observables/flow_observables.hpp"

namespace rheodem {

std::optional<FlowKind> flow_kind(const std::string& name) {
  if (name == "shear") return FlowKind::shear;
  if (name == "planar") return FlowKind::planar;
  if (name == "uniaxial") return FlowKind::uniaxial;
  if (name == "biaxial") return FlowKind::biaxial;
  return std::nullopt;
}

const char* flow_name(FlowKind k) {
  switch (k) {
    case FlowKind::shear: return "shear";
    case FlowKind::planar: return "planar";
    case FlowKind::uniaxial: return "uniaxial";
    case FlowKind::biaxial: return "biaxial";
  }
  return "?";
}

double scalar_component(FlowKind k, const Mat3& t) {
  switch (k) {
    case FlowKind::shear: return 0.5 * (t(0, 1) + t(1, 0));
    case FlowKind::planar: return t(1, 1) - t(0, 0);
    case FlowKind::uniaxial: return t(2, 2) - t(0, 0);
    case FlowKind::biaxial: return t(0, 0) - t(2, 2);
  }
  return 0.0;
}

double newtonian_trouton(FlowKind k) {
  switch (k) {
    case FlowKind::shear: return 1.0;
    case FlowKind::planar: return 4.0;
    case FlowKind::uniaxial: return 3.0;
    case FlowKind::biaxial: return 6.0;
  }
  return 0.0;
}

FlowObservables flow_observables(FlowKind k, const Mat3& s, double rate, double eta_f) {
  FlowObservables o;
  o.viscosity = scalar_component(k, s) / rate / eta_f;
  o.n1 = s(0, 0) - s(1, 1);
  o.n2 = s(1, 1) - s(2, 2);
  o.pressure = -trace(s) / 3.0;
  return o;
}

}  // namespace rheodem
