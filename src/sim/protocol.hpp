// Flow protocols: a run as a list of segments, each a flow (any velocity gradient per
// unit rate G), a rate and a strain, or an oscillation of a flow. Within a segment, after
// a time tau since its start, the cell strain (the argument of the segment's deformation
// law, started from the cell the previous segment left) and the velocity gradient are
//   steady:       gamma(tau) = g tau,                 Gamma = g G;
//   oscillatory:  gamma(tau) = gamma0 sin(omega tau),  Gamma = gamma0 omega cos(omega tau) G,
// with the nominal rate g = gamma0 omega (the peak rate). The run's strain coordinate
// (the time series' "strain") advances by g dt per step in every segment, so a segment of
// strain S lasts S / g (an oscillatory one 2 pi cycles gamma0 of strain coordinate).
//
// A segment change keeps every particle's velocity relative to the flow
// (U - Gamma_old y becomes U - Gamma_new y, as an instantaneous change of the imposed
// flow would), every contact's spring, and the cell; only the deformation law and the
// neighbour list start anew (exactly as continuing a checkpoint in a new flow).
// Segments start on whole steps of one dt for the whole run.
#pragma once

#include <limits>
#include <memory>
#include <vector>

#include "box/boundaries.hpp"
#include "box/deformation.hpp"
#include "observables/flow_observables.hpp"

namespace rheodem {

struct Segment {
  FlowKind flow = FlowKind::shear;
  Mat3 gradient;                  // G, per unit rate
  double rate = 0.0;              // g (oscillatory: gamma0 omega)
  double strain = std::numeric_limits<double>::infinity();  // length in strain coordinate
  Boundaries boundaries = Boundaries::lees_edwards;
  bool oscillatory = false;
  double amplitude = 0.0;         // gamma0
  double frequency = 0.0;         // omega (angular, per unit time)

  double cell_strain(double tau) const;  // gamma(tau)
  double rate_at(double tau) const;      // d gamma / d tau
  double duration() const { return strain / rate; }
};

// First step of every segment and, last, the total number of steps (a segment of
// infinite strain never ends: its end is the largest long).
std::vector<long> segment_begins(const std::vector<Segment>& segments, double dt);

// The segment a state after `step` steps belongs to (a step that ends one segment still
// belongs to it; the next step starts the next segment).
int segment_of(const std::vector<long>& begins, long step);

// The cell each segment starts from, computed from the run's starting cell by running
// each segment's deformation law to its end (the same evaluation the time loop makes, so
// the two agree to the last bit).
std::vector<Mat3> segment_start_cells(const std::vector<Segment>& segments, const std::vector<long>& begins,
                                      const Mat3& initial, double dt);

// The deformation law of segment k from its starting cell; throws std::runtime_error naming
// the segment when its boundaries cannot start from that cell.
std::unique_ptr<Deformation> segment_deformation(const std::vector<Segment>& segments, int k,
                                                 const Mat3& start);

// The strain coordinate at which the cell's thinnest width first falls below
// `min_width` over the whole protocol (infinity: never; every segment's law is scanned
// over its run, an oscillatory one over its first period).
double protocol_box_limit(const std::vector<Segment>& segments, const Mat3& initial, double dt,
                          double min_width);

}  // namespace rheodem
