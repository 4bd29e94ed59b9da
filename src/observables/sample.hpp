// What a run measures at one moment: the stress by origin, the flow's observables, the
// contact statistics and fabric, and where the run is (step, strain, time, segment, cell).
// One time-series row.
#pragma once

#include "core/vec3.hpp"
#include "observables/contact_statistics.hpp"
#include "observables/flow_observables.hpp"
#include "observables/stress.hpp"

namespace rheodem {

struct Sample {
  long step = 0;
  double strain = 0.0;
  double time = 0.0;
  int segment = 0;             // protocol segment (0-based)
  double segment_strain = 0.0; // cell strain gamma of the segment's deformation law
  double rate = 0.0;           // instantaneous d gamma / dt (oscillatory segments vary)
  StressParts stress;
  FlowObservables flow;
  ContactStatistics contacts;
  double scalar_fabric = 0.0;  // the flow's scalar A (A_xy, A_yy - A_xx, ...; table in flow_observables.hpp)
  Mat3 lattice;
};

}  // namespace rheodem
