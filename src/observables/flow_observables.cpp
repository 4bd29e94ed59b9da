#include "observables/flow_observables.hpp"

#include <cmath>
#include <stdexcept>

#include "flow/imposed_flow.hpp"

namespace rheodem {

std::optional<FlowKind> flow_kind(const std::string& name) {
  if (name == "shear") return FlowKind::shear;
  if (name == "planar") return FlowKind::planar;
  if (name == "uniaxial") return FlowKind::uniaxial;
  if (name == "biaxial") return FlowKind::biaxial;
  if (name == "general") return FlowKind::general;
  return std::nullopt;
}

const char* flow_name(FlowKind k) {
  switch (k) {
    case FlowKind::shear: return "shear";
    case FlowKind::planar: return "planar";
    case FlowKind::uniaxial: return "uniaxial";
    case FlowKind::biaxial: return "biaxial";
    case FlowKind::general: return "general";
  }
  return "?";
}

Mat3 preset_gradient(FlowKind k) {
  switch (k) {
    case FlowKind::shear: return ImposedFlow::simple_shear(1.0).gradient;
    case FlowKind::planar: return ImposedFlow::planar(1.0).gradient;
    case FlowKind::uniaxial: return ImposedFlow::uniaxial(1.0).gradient;
    case FlowKind::biaxial: return ImposedFlow::biaxial(1.0).gradient;
    case FlowKind::general: break;
  }
  throw std::invalid_argument("a general flow has no preset gradient");
}

namespace {
double contract(const Mat3& a, const Mat3& b) {
  double s = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s += a(i, j) * b(i, j);
  return s;
}
}  // namespace

double scalar_component(FlowKind k, const Mat3& t, const Mat3& e) {
  switch (k) {
    case FlowKind::shear: return 0.5 * (t(0, 1) + t(1, 0));
    case FlowKind::planar: return t(1, 1) - t(0, 0);
    case FlowKind::uniaxial: return t(2, 2) - t(0, 0);
    case FlowKind::biaxial: return t(0, 0) - t(2, 2);
    case FlowKind::general: {
      const double e_abs = std::sqrt(2.0 * contract(e, e));
      return e_abs > 0.0 ? contract(t, e) / e_abs : 0.0;
    }
  }
  return 0.0;
}

double newtonian_trouton(FlowKind k) {
  switch (k) {
    case FlowKind::shear: return 1.0;
    case FlowKind::planar: return 4.0;
    case FlowKind::uniaxial: return 3.0;
    case FlowKind::biaxial: return 6.0;
    case FlowKind::general: return 1.0;
  }
  return 0.0;
}

FlowObservables flow_observables(FlowKind k, const Mat3& s, const Mat3& e, double rate,
                                 double eta_f) {
  FlowObservables o;
  if (k == FlowKind::general) {
    const double e2 = 2.0 * contract(e, e);
    o.viscosity = e2 > 0.0 ? contract(s, e) / e2 / eta_f : 0.0;
  } else {
    o.viscosity = scalar_component(k, s, e) / rate / eta_f;
  }
  o.n1 = s(0, 0) - s(1, 1);
  o.n2 = s(1, 1) - s(2, 2);
  o.pressure = -trace(s) / 3.0;
  return o;
}

}  // namespace rheodem
