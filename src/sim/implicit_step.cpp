// The inertialess step with implicit contact springs (overdamped/scheme.hpp): Newton
// iterations on the force balance with the contact forces at the step's end, as the step
// itself makes them.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>
#include <sstream>

#include "box/matrix_exponential.hpp"
#include "forces/lubrication.hpp"
#include "forces/lubrication_coefficients.hpp"
#include "integrate/velocity_verlet.hpp"
#include "overdamped/contact_resistance.hpp"
#include "overdamped/force_balance.hpp"
#include "forces/pair_geometry.hpp"
#include "overdamped/stress_control.hpp"
#include "observables/stress.hpp"
#include "sim/simulation.hpp"

namespace rheodem {

namespace {
// Forces and torques of every particle as one vector (6 per particle).
Eigen::VectorXd gather_forces(const Particles& p) {
  Eigen::VectorXd f(6 * p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      f(Eigen::Index(6 * i) + k) = p.force[i][k];
      f(Eigen::Index(6 * i) + 3 + k) = p.torque[i][k];
    }
  return f;
}

// Velocities and angular velocities relative to the flow, as one vector.
Eigen::VectorXd relative_velocities(const ImposedFlow& flow, const Particles& p) {
  Eigen::VectorXd u(6 * p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 du = p.velocity[i] - flow.velocity(p.position[i]);
    const Vec3 dw = p.angular_velocity[i] - flow.angular_velocity;
    for (int k = 0; k < 3; ++k) {
      u(Eigen::Index(6 * i) + k) = du[k];
      u(Eigen::Index(6 * i) + 3 + k) = dw[k];
    }
  }
  return u;
}

Vec3 translation(const Eigen::VectorXd& u, std::size_t i) { return {u(6 * i), u(6 * i + 1), u(6 * i + 2)}; }
Vec3 rotation(const Eigen::VectorXd& u, std::size_t i) { return {u(6 * i + 3), u(6 * i + 4), u(6 * i + 5)}; }

// p's velocities set to flow's plus u.
void set_velocities(const ImposedFlow& flow, const Eigen::VectorXd& u, Particles& p) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.velocity[i] = flow.velocity(p.position[i]) + translation(u, i);
    p.angular_velocity[i] = flow.angular_velocity + rotation(u, i);
  }
}

// A touching pair at the Coulomb limit: its tangential force on i is -mu k_n delta t.
struct SlidingContact {
  int i = 0, j = 0;
  Vec3 n, t, nxt;  // normal (from j to i), the spring's direction, n x t
  double a1 = 0.0, a2 = 0.0;
  double c = 0.0;  // mu k_n h
};

std::vector<SlidingContact> sliding_contacts(const Box& box, const Particles& p, const PairList& list,
                                             const ContactHistory& springs, double h, const ContactParams& params) {
  std::vector<SlidingContact> out;
  if (!(params.mu > 0.0) || !(params.k_t > 0.0)) return out;
  for_each_listed_pair(box, p, list, [&](const PairGeometry& g) {
    const double delta = -g.gap;
    const Vec3& u = springs.spring[g.q];
    if (!(delta > 0.0) || !contact_at_coulomb_limit(u, delta, params) || norm2(u) == 0.0) return;
    SlidingContact c;
    c.i = g.i;
    c.j = g.j;
    c.n = g.n;
    c.t = u / norm(u);
    c.nxt = cross(c.n, c.t);
    c.a1 = g.a1;
    c.a2 = g.a2;
    c.c = params.mu * params.k_n * h;
    out.push_back(c);
  });
  return out;
}

// A lubricated pair of the Euler scheme's geometry g: its normal resistance XA (eta_f
// included) and normal there.
struct NormalLubrication {
  int i = 0, j = 0, q = 0;
  double xa = 0.0, dist = 0.0;
  Vec3 n, shift;
};

std::vector<NormalLubrication> normal_lubrication(const Box& box, const Particles& p, const PairList& list,
                                                  const LubricationParams& lub) {
  std::vector<NormalLubrication> out;
  for_each_listed_pair(box, p, list, [&](const PairGeometry& g) {
    if (!lubrication_acts(g.gap, lub)) return;
    NormalLubrication l;
    l.i = g.i;
    l.j = g.j;
    l.q = g.q;
    l.dist = g.dist;
    l.xa = lub.eta_f * lubrication_scalars(g.gap, lubrication_coefficients(g.a1, g.a2), lub).xa;
    l.n = g.n;
    l.shift = g.shift;
    out.push_back(l);
  });
  return out;
}

}  // namespace

bool Simulation::trial_step(const Box& gbox, const ImposedFlow& gflow, const Particles& g, const Eigen::VectorXd& u,
                            const Mat3& M, double h, const Mat3& affine, const ImposedFlow& next) {
  const InteractionSettings contact = non_hydrodynamic(s_.interactions);
  const Vec3& x0 = flow_.stagnation_point;
  // The springs grow over the step with the slip of the velocities at g's geometry,
  // uncapped: the Coulomb limit is that of the overlap at the step's end (backward Euler).
  InteractionSettings growth = contact;
  if (growth.contact.mu > 0.0) growth.contact.mu = std::numeric_limits<double>::infinity();
  if (growth.contact.mu_r > 0.0) growth.contact.mu_r = std::numeric_limits<double>::infinity();
  trial_start_ = g;
  set_velocities(gflow, u, trial_start_);
  trial_grown_ = history_;
  compute_forces(gbox, gflow, nl_.pairs(), growth, h, trial_start_, trial_grown_, scratch_);
  trial_springs_ = trial_grown_;
  // The positions: y -> exp(Gamma h) y + h M u (drift, with U = Gamma y + M u at the start).
  trial_ = p_;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    trial_.velocity[i] = M * translation(u, i) + gflow.gradient * (p_.position[i] - x0);
    trial_.angular_velocity[i] = trial_start_.angular_velocity[i];
  }
  drift(trial_, h, gflow.gradient, next.gradient, affine, x0);
  trial_box_ = Box(affine * box_.lattice());
  trial_flow_ = next;
  if (nl_.needs_rebuild(trial_box_, trial_.position)) return false;
  const ForceReport r = compute_forces(trial_box_, next, nl_.pairs(), contact, 0.0, trial_, trial_springs_, scratch_);
  return r.finite;
}

Simulation::NewtonOutcome Simulation::solve_implicit_step(const Box& gbox, const ImposedFlow& gflow,
                                                           const Particles& g, double h, const ImposedFlow& next,
                                                           const Mat3& affine, const Mat3& M) {
  const bool midpoint = s_.overdamped.scheme == OverdampedScheme::midpoint;
  // The imposed flow the hydrodynamics see: the midpoint's; in the Euler scheme the step's
  // mean, (exp(Gamma h) - I) / h, so that the velocities they resist are the displacements
  // of the step over h (with Gamma itself a pair held at rest by a contact would seem to
  // approach at Gamma^2 h r / 2, and lubrication would carry a share of its load).
  ImposedFlow hflow = gflow;
  if (!midpoint) {
    hflow = ImposedFlow::from_gradient((1.0 / h) * (affine - Mat3::identity()), gflow.rate);
    hflow.stagnation_point = gflow.stagnation_point;
  }
  // The hydrodynamics (drag, lubrication, contact dashpots) at g: R and F_E.
  const ResistanceSystem sys = assemble_resistance(gbox, hflow, g, nl_.pairs(), s_.interactions.lubrication,
                                                   s_.interactions.lub, implicit_contacts(0.0, &history_));
  // The guess: the state's velocities relative to its flow (the last step's solution; the
  // midpoint's predictor keeps them, and a stress-controlled trial rate changes only the
  // affine part).
  Eigen::VectorXd u = relative_velocities(flow_, p_);
  const double tol = s_.overdamped.tolerance;
  // The residual rounding leaves: positions are known to a few units in the last place of
  // their coordinates, so each contact's force to about k_n times that.
  double extent = 0.0;
  for (const Vec3& x : p_.position) extent = std::max({extent, std::abs(x.x), std::abs(x.y), std::abs(x.z)});
  const double rounding = 16.0 * std::numeric_limits<double>::epsilon() * s_.interactions.contact.k_n *
                          std::max(extent, 1.0) * std::sqrt(double(nl_.pairs().size()) + 1.0);
  SolveReport report;
  report.ok = true;
  newton_residuals_.clear();
  Eigen::VectorXd Ru, balance;
  double scale = 0.0;
  // The Euler scheme's lubrication resists the pair's normal motion over the step, the
  // change of its separation over h (a secant), not the normal part of its velocities at g:
  // those see a pair turning at constant separation approach at h |U_t|^2 / 2r, a load
  // that lubrication's resistance (hundreds of times the drag) turns into a large force.
  // The correction XA n (n . dU - (|r_end| - |r|) / h) leaves the Jacobian unchanged to
  // first order in h.
  std::vector<NormalLubrication> secant;
  if (!midpoint && s_.interactions.lubrication)
    secant = normal_lubrication(gbox, g, nl_.pairs(), s_.interactions.lub);
  // The step's end at velocities v, and the residual of its force balance (false: the end
  // left the list's reach or a force is not finite).
  auto evaluate = [&](const Eigen::VectorXd& v, double& residual) {
    if (!trial_step(gbox, hflow, g, v, M, h, affine, next)) return false;
    Eigen::VectorXd Fc = gather_forces(trial_);
    for (const NormalLubrication& l : secant) {
      const Vec3 dU = hflow.velocity(g.position[l.i]) + translation(v, std::size_t(l.i)) -
                      (hflow.velocity(g.position[l.j] + l.shift) + translation(v, std::size_t(l.j)));
      const double dist_end = listed_pair_geometry(trial_box_, trial_, nl_.pairs(), l.i, l.q).dist;
      const Vec3 f = (l.xa * (dot(l.n, dU) - (dist_end - l.dist) / h)) * l.n;
      for (int x = 0; x < 3; ++x) {
        Fc(6 * l.i + x) += f[x];
        Fc(6 * l.j + x) -= f[x];
      }
    }
    balance = sys.rhs_E + Fc;
    sys.R.multiply(v, Ru);
    scale = sys.rhs_E.norm() + Fc.norm();
    residual = (balance - Ru).norm();
    return true;
  };
  touching_.assign(std::size_t(nl_.pairs().size()), 0);
  for_each_listed_pair(box_, p_, nl_.pairs(),
                       [&](const PairGeometry& pair) { touching_[std::size_t(pair.q)] = pair.touching(); });
  double residual = 0.0;
  if (!evaluate(u, residual)) return NewtonOutcome::left_list;
  for (int k = 0;; ++k) {
    newton_residuals_.push_back(scale > 0.0 ? residual / scale : 0.0);
    if (residual <= std::max(tol * scale, rounding)) {
      report.residual = newton_residuals_.back();
      report.newton = k;
      last_solve_ = report;
      return NewtonOutcome::converged;
    }
    if (k == kMaxNewtonIterations) return NewtonOutcome::not_converged;
    // Nothing acts at this trial (no pair touches or is lubricated): R u = 0 has the solution
    // u = 0 exactly, the affine motion.
    if (balance.isZero(0.0) && k == 0) {
      u.setZero();
      if (!evaluate(u, residual)) return NewtonOutcome::not_converged;
      continue;
    }
    // Linearised about this trial: F_c(u') = F_c(u) - h K (u' - u), K at the trial's end;
    // J = R + h K.
    BlockMatrix J = sys.R;
    // The first iterate keeps every contact of the state: one the guess has opened is
    // most likely a contact barely loaded, which without its spring the correction would
    // press far into overlap.
    Eigen::VectorXd virtual_force = Eigen::VectorXd::Zero(u.size());
    if (s_.interactions.contacts)
      add_contact_stiffness(J, nullptr, nullptr, trial_box_, trial_, nl_.pairs(), trial_springs_, h,
                            s_.interactions.contact, &trial_grown_, k == 0 ? &touching_ : nullptr, &virtual_force);
    if (s_.interactions.repulsion)
      add_repulsion_stiffness(J, trial_box_, trial_, nl_.pairs(), h, s_.interactions.rep);
    // A sliding contact's tangential force mu k_n delta t grows with its overlap: the part
    // of the Jacobian that makes it nonsymmetric.
    const std::vector<SlidingContact> sliding =
        s_.interactions.contacts
            ? sliding_contacts(trial_box_, trial_, nl_.pairs(), trial_springs_, h, s_.interactions.contact)
            : std::vector<SlidingContact>{};
    const NonsymmetricPart coupling = [&sliding](const Eigen::VectorXd& x, Eigen::VectorXd& y) {
      for (const SlidingContact& c : sliding) {
        const Eigen::Index i = 6 * Eigen::Index(c.i), j = 6 * Eigen::Index(c.j);
        const double s = c.c * (c.n.x * (x(i) - x(j)) + c.n.y * (x(i + 1) - x(j + 1)) + c.n.z * (x(i + 2) - x(j + 2)));
        for (int d = 0; d < 3; ++d) {
          y(i + d) -= s * c.t[d];
          y(j + d) += s * c.t[d];
          y(i + 3 + d) += c.a1 * s * c.nxt[d];
          y(j + 3 + d) += c.a2 * s * c.nxt[d];
        }
      }
    };
    // The Newton correction J du = g, to half the tolerance. (Solved only to a share of |g|
    // that shrinks with it, the iterates took more solves and as many Krylov iterations.)
    const Eigen::VectorXd misfit = balance - Ru + virtual_force;
    const double target = 0.5 * tol * scale;
    Eigen::VectorXd du = Eigen::VectorXd::Zero(misfit.size());
    const SolveReport r = sliding.empty()
                              ? solver_->solve_to(J, misfit, du, target, /*reuse_preconditioner=*/k > 0)
                              : solver_->solve_to(J, coupling, misfit, du, target, k > 0);
    report.iterations += r.iterations;
    report.shift = std::max(report.shift, r.shift);
    ++newton_solves_;
    if (!r.ok) {
      last_solve_ = r;
      check_solve();
    }
    // The Newton step, halved while it does not lower the residual (a contact it opens or
    // closes makes the balance only piecewise linear; the last halving is kept).
    const Eigen::VectorXd from = u, step = du;
    double fraction = 1.0;
    for (int halving = 0;; ++halving) {
      u = from + fraction * step;
      double tried = 0.0;
      if (!evaluate(u, tried)) return NewtonOutcome::not_converged;
      if (tried < (1.0 - 1e-4 * fraction) * residual || halving == kMaxLineSearchHalvings) {
        residual = tried;
        break;
      }
      fraction *= 0.5;
    }
  }
}

Simulation::NewtonOutcome Simulation::try_implicit_step(double t0, double t1, double rate) {
  const Segment& seg = protocol_[seg_];
  const Vec3& x0 = flow_.stagnation_point;
  const double h = t1 - t0;
  const bool ctl = controlled();
  const bool midpoint = s_.overdamped.scheme == OverdampedScheme::midpoint;
  // The cell strain from the step's start to its time t (stress control: at the trial rate).
  auto strain_to = [&](double t) { return ctl ? rate * (t - t0) : seg.cell_strain(t) - seg.cell_strain(t0); };
  const ImposedFlow next = ctl ? controlled_flow(rate) : seg.oscillatory ? flow_at(t1) : flow_;
  const Mat3 affine = h == s_.dt && !seg.oscillatory && !ctl ? affine_step_
                                                              : matrix_exponential(strain_to(t1) * seg.gradient);
  // The Euler scheme's hydrodynamics at the step's start, with the step's flow.
  if (!midpoint) return solve_implicit_step(box_, ctl ? next : flow_, p_, h, next, affine, Mat3::identity());
  // The hydrodynamics at the midpoint, predicted with the state's velocities.
  const double th = t0 + 0.5 * h;
  const ImposedFlow half_flow = ctl ? next : seg.oscillatory ? flow_at(th) : flow_;
  const Mat3 half_affine = matrix_exponential(strain_to(th) * seg.gradient);
  half_ = p_;
  drift(half_, 0.5 * h, flow_.gradient, half_flow.gradient, half_affine, x0);
  const Box half_box(half_affine * box_.lattice());
  if (nl_.needs_rebuild(half_box, half_.position)) return NewtonOutcome::left_list;
  return solve_implicit_step(half_box, half_flow, half_, h, next, affine, half_affine);
}

double Simulation::trial_controlled_scalar() {
  // The stress the run measures after the step (measure()): every force at the trial's end.
  Particles p = trial_;
  ContactHistory springs = trial_springs_;
  check_force_report(compute_forces(trial_box_, trial_flow_, nl_.pairs(), s_.interactions, 0.0, p, springs, scratch_));
  const StressParts sigma = measure_stress(trial_box_, trial_flow_, p, nl_.pairs(), scratch_, springs, s_.interactions);
  return controlled_scalar(s_.control, sigma.total());
}

Simulation::NewtonOutcome Simulation::solve_controlled_step(double t0, double t1, double& rate) {
  // The rate whose step ends at the target (the stress measured after the step): secant
  // iterations on the rate, each a Newton solve of the step at that rate, kept within a
  // factor 1.5 of the last rate tried and, once rates on both sides of the target are
  // known, inside that bracket (bisecting when the secant leaves it). Nothing is carried
  // from step to step, so that a restart from a checkpoint takes the same iterates.
  const double target = s_.control.value;
  const double tol = std::max(s_.overdamped.tolerance, 1e-12) * std::abs(target);
  double g = rate;
  double below = 0.0, above = std::numeric_limits<double>::infinity();  // rates with S < and > target
  double g_prev = 0.0, s_prev = 0.0;
  for (int k = 0; k <= kMaxRateIterations; ++k) {
    const NewtonOutcome out = try_implicit_step(t0, t1, g);
    if (out != NewtonOutcome::converged) return out;
    const double value = trial_controlled_scalar();
    if (std::abs(value - target) <= tol) {
      rate = g;
      controlled_value_ = value;
      return NewtonOutcome::converged;
    }
    if (value < target) below = std::max(below, g);
    else above = std::min(above, g);
    // The slope: a secant through the last two rates, at the first the stress as if
    // proportional to the rate.
    const double slope = k == 0 ? value / g : (value - s_prev) / (g - g_prev);
    double next_g = slope > 0.0 ? g + (target - value) / slope : (value < target ? 1.5 * g : g / 1.5);
    next_g = std::clamp(next_g, g / 1.5, 1.5 * g);
    if (!(next_g > below && next_g < above))
      next_g = std::isfinite(above) && below > 0.0 ? 0.5 * (below + above) : (value < target ? 1.5 * g : g / 1.5);
    g_prev = g;
    s_prev = value;
    g = next_g;
  }
  return NewtonOutcome::not_converged;
}

bool Simulation::advance_implicit(double t0, double t1) {
  const Segment& seg = protocol_[seg_];
  const bool ctl = controlled();
  newton_failed_ = false;
  double rate = rate_;
  for (int attempt = 0;; ++attempt) {
    const NewtonOutcome out = ctl ? solve_controlled_step(t0, t1, rate) : try_implicit_step(t0, t1, rate);
    if (out == NewtonOutcome::converged) break;
    if (out == NewtonOutcome::left_list && attempt == 0) {
      rebuild();  // a list for the current positions, then again
      continue;
    }
    newton_failed_ = out == NewtonOutcome::not_converged;
    return false;  // a shorter step
  }
  std::swap(p_, trial_);
  std::swap(history_, trial_springs_);
  flow_ = trial_flow_;
  if (ctl) {
    rate_ = rate;
    clock_time_ += t1 - t0;
    clock_strain_ += rate * (t1 - t0);
  }
  enter_cell(ctl ? clock_strain_ : seg.cell_strain(t1));
  // The state's velocities are those of the step: they balance its contact forces.
  evaluate_forces(0.0);
  mark_sliding_contacts(box_, p_, nl_.pairs(), s_.interactions.contact, history_);
  return true;
}

}  // namespace rheodem
