#include "config/derived.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/constants.hpp"
#include "forces/resistances.hpp"
#include "overdamped/scheme.hpp"

namespace rheodem {

namespace {
// Extreme but finite inputs (a rate of 1e-300, a viscosity of 1e300) must not make a
// step count overflow, a step infinite, or a run of zero steps: every number a run
// depends on is finite and in range, or the configuration is refused.
void sanity_checks(DerivedNumbers& d, const Config& c, double g, double steps_per_strain) {
  std::ostringstream m;  // inputs are echoed with all their digits (exact_number), the rest to 6
  auto problem = [&] {
    d.problems.push_back(m.str());
    m.str("");
  };
  if (!(g > 0.0) || !std::isfinite(g)) {
    m << "the strain rate " << g << " is not a positive finite number";
    problem();
  }
  if (!(d.dt > 0.0) || !std::isfinite(d.dt)) {
    m << "the time step dt = " << exact_number(d.dt) << " that follows from the configuration is not a positive finite number "
      << "(check flow.rate, fluid.eta_f, contacts.k_n, system.radius and system.density)";
    problem();
    return;
  }
  if (!(steps_per_strain >= 1.0)) {
    m << "one time step carries a strain of " << g * d.dt << ", more than 1: run.dt or the rate is far too large";
    problem();
  }
  const double total = std::max(steps_per_strain * c.run.strain, 0.0);
  if (total < 0.5) {
    m << "run.strain = " << exact_number(c.run.strain) << " is less than the strain of one time step (" << g * d.dt
      << "): the run would take no step";
    problem();
  }
  // Frames and checkpoints more often than once a step would come every step.
  const double per_step = g * d.dt;
  const std::pair<const char*, double> intervals[] = {{"output.dump_interval", c.output.dump_interval},
                                                      {"output.checkpoint_interval", c.output.checkpoint_interval}};
  for (const auto& [name, interval] : intervals)
    if (interval > 0.0 && interval < (1.0 - 1e-9) * per_step) {
      m << name << " = " << exact_number(interval) << " is shorter than the strain of one time step (" << per_step
        << "): use 0 (none) or at least " << exact_number(per_step);
      problem();
    }
  if (!(total < kMaxSteps)) {
    m << "the run would take " << total << " steps (" << steps_per_strain << " per unit strain), more than "
      << kMaxSteps << ": check flow.rate, run.strain, run.dt and the time scales below";
    problem();
  }
  const double checked[] = {d.stokes, d.rate_hat, d.viscous_rate};
  const char* names[] = {"the Stokes number rho g a^2 / eta_f", "the stiffness-scaled rate",
                         "eta_f a g / k_n"};
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(checked[k])) {
      m << names[k] << " = " << checked[k] << " is not finite (the inputs are too extreme for double precision)";
      problem();
    }
}
}  // namespace

InteractionSettings interaction_settings(const Config& c) {
  InteractionSettings i;
  i.lubrication = c.lubrication.enabled;
  i.contacts = c.contacts.enabled;
  i.eta_f = c.fluid.eta_f;
  i.lub.eta_f = c.fluid.eta_f;
  i.lub.h_cut = c.lubrication.h_cut * c.system.radius;
  i.lub.h_min = c.lubrication.h_min * c.system.radius;
  i.repulsion = c.repulsion.enabled;
  i.rep.f0 = c.repulsion.f0;
  i.rep.debye_length = c.repulsion.debye_length * c.system.radius;
  i.rep.h_cut = c.repulsion.h_cut * c.system.radius;
  i.contact.k_n = c.contacts.k_n;
  i.contact.k_t = c.contacts.kt_over_kn * c.contacts.k_n;
  i.contact.mu = c.contacts.mu;
  i.contact.gamma_n = c.contacts.dashpot_n;
  i.contact.gamma_t = c.contacts.dashpot_t;
  i.contact.k_r = c.contacts.kr_over_kn * c.contacts.k_n;
  i.contact.mu_r = c.contacts.mu_roll;
  return i;
}

bool friction_sub_steps_act(const Config& c) {
  return c.contacts.enabled && c.contacts.mu > 0.0 && c.overdamped.springs == "exact";
}

DerivedNumbers derive(const Config& c) {
  DerivedNumbers d;
  const double a = c.system.radius;
  const double rho = c.system.density;
  // The fastest rate of the run sets St, the stiffness-scaled rate and the time step.
  double g = c.flow.rate;
  if (!c.protocol.empty()) {
    g = 0.0;
    for (const auto& seg : c.protocol) g = std::max(g, seg.rate);
  }
  d.stokes = rho * g * a * a / c.fluid.eta_f;
  d.rate_hat = 2.0 * g * a / std::sqrt(c.contacts.k_n / (2.0 * rho * a));
  const double m = rho * 4.0 / 3.0 * kPi * a * a * a;
  const double m_eff = 0.5 * m;
  const double inf = std::numeric_limits<double>::infinity();
  // The stiffest spring sets the contact time (the tangential or rolling one only if stiffer
  // than k_n).
  const double k_max =
      std::max({c.contacts.k_n, c.contacts.kt_over_kn * c.contacts.k_n, c.contacts.kr_over_kn * c.contacts.k_n});
  d.contact_time = c.contacts.enabled ? kPi * std::sqrt(m_eff / k_max) : inf;
  const double gamma_n = c.contacts.enabled ? c.contacts.dashpot_n : 0.0;
  const double gamma_t = c.contacts.enabled ? c.contacts.dashpot_t : 0.0;
  if (c.lubrication.enabled) {
    const double xi = 2.0 * c.lubrication.h_min * a / (2.0 * a);
    d.damping_time = m_eff / (c.fluid.eta_f * lubrication_resistances(a, a, xi).XA11 + gamma_n);
  } else {
    d.damping_time = m / (6.0 * kPi * c.fluid.eta_f * a);  // Stokes drag alone
    if (gamma_n > 0.0) d.damping_time = std::min(d.damping_time, m_eff / gamma_n);
  }
  // A tangential dashpot damps the pair's co-rotation fastest: I w' = -2 a^2 gamma_t w,
  // I = 2 m a^2 / 5, so in m / (5 gamma_t).
  if (gamma_t > 0.0) d.damping_time = std::min(d.damping_time, m / (5.0 * gamma_t));
  d.overdamped = c.run.integrator == "overdamped";
  d.viscous_rate = c.contacts.enabled ? c.fluid.eta_f * a * g / c.contacts.k_n : 0.0;
  // Without inertia: a spring pressing two spheres apart against their drag 6 pi eta_f a
  // and a normal dashpot relaxes as exp(-2 k_n t / (6 pi eta_f a + 2 gamma_n)); explicit
  // Euler is stable below twice that time.
  d.relaxation_time = c.contacts.enabled ? (6.0 * kPi * c.fluid.eta_f * a + 2.0 * gamma_n) / c.contacts.k_n : inf;
  // A rolling spring k_r turns two small spheres (R = a/2) against their rotational drag
  // 8 pi eta_f a^3 in 8 pi eta_f a^3 / (2 k_r R^2) = 16 pi eta_f a / k_r.
  if (c.contacts.enabled && c.contacts.kr_over_kn > 0.0)
    d.relaxation_time =
        std::min(d.relaxation_time, 16.0 * kPi * c.fluid.eta_f * a / (c.contacts.kr_over_kn * c.contacts.k_n));
  const bool explicit_springs = d.overdamped && c.contacts.enabled && c.overdamped.springs == "explicit";
  // The stiffest central law (the repulsion), stiffest just outside contact.
  const double k_r = central_max_stiffness(interaction_settings(c));
  d.central_time = k_r > 0.0 ? kPi * std::sqrt(m_eff / k_r) : inf;
  d.central_relaxation_time = k_r > 0.0 ? 6.0 * kPi * c.fluid.eta_f * a / k_r : inf;
  // Without inertia the central laws are implicit only where the step's end is solved exactly
  // (overdamped.springs = "exact": Newton iterations on the forces at the step's end);
  // otherwise it is taken at the step's start, explicitly.
  const bool explicit_central = d.overdamped && k_r > 0.0 && c.overdamped.springs != "exact";
  if (c.run.dt > 0.0) {
    d.dt = c.run.dt;
  } else {
    // The largest stable (or, without inertia, accurate) step, shortened so that one
    // output interval is a whole number of steps (rows then fall exactly on the strain grid).
    double raw = std::min({d.contact_time / c.run.contact_steps, d.central_time / c.run.contact_steps,
                           c.run.damping_fraction * d.damping_time});
    if (d.overdamped) {
      raw = c.overdamped.strain_step / g;
      if (explicit_springs) raw = std::min(raw, c.overdamped.explicit_fraction * d.relaxation_time);
      if (explicit_central) raw = std::min(raw, c.overdamped.explicit_fraction * d.central_relaxation_time);
    }
    const double per_interval = std::max(1.0, std::ceil(c.output.interval / (g * raw) - 1e-9));
    d.dt = c.output.interval / (g * per_interval);
    // An interval shorter than one step would shorten the step to fit it: refuse instead.
    if (per_interval == 1.0 && std::isfinite(raw) && c.output.interval < (1.0 - 1e-9) * g * raw) {
      std::ostringstream note;
      note << "output.interval = " << exact_number(c.output.interval) << " is shorter than the strain of one time step ("
           << g * raw << "): the step would be shortened " << g * raw / c.output.interval
           << " times to fit it. Use output.interval >= " << exact_number(g * raw) << ", or set run.dt";
      d.problems.push_back(note.str());
    }
  }
  d.contact_steps = d.contact_time / d.dt;
  d.central_steps = d.central_time / d.dt;
  d.damping_steps = d.damping_time / d.dt;
  const double steps_per_strain = 1.0 / (g * d.dt);
  d.steps_per_strain = std::isfinite(steps_per_strain) && steps_per_strain < kMaxSteps
                           ? long(std::llround(steps_per_strain))
                           : -1;
  sanity_checks(d, c, g, steps_per_strain);
  if (!d.problems.empty() && !std::isfinite(d.dt)) return d;

  std::ostringstream msg;
  if (d.overdamped) {
    // Without inertia the mass sets no time scale: only explicit springs limit the step.
    if (explicit_springs && !c.run.allow_unresolved_dt && d.dt > kMaxExplicitRelaxationSteps * d.relaxation_time) {
      msg << "run.dt = " << exact_number(d.dt) << " exceeds " << kMaxExplicitRelaxationSteps
          << " x 6 pi eta_f a / k_n = " << kMaxExplicitRelaxationSteps * d.relaxation_time
          << ": explicit contact springs are unstable there. Use overdamped.springs = \"implicit\", a smaller "
             "dt or \"auto\", or set run.allow_unresolved_dt = true";
      d.problems.push_back(msg.str());
    }
    if (explicit_central && !c.run.allow_unresolved_dt &&
        d.dt > kMaxExplicitRelaxationSteps * d.central_relaxation_time) {
      msg.str("");
      msg << "run.dt = " << exact_number(d.dt) << " exceeds " << kMaxExplicitRelaxationSteps
          << " x 6 pi eta_f a / k (the repulsion: k = F0 / lambda_D) = " << kMaxExplicitRelaxationSteps * d.central_relaxation_time
          << ": the central laws (the repulsion), taken explicitly with overdamped.springs = \"" << c.overdamped.springs
          << "\", are unstable there. Use overdamped.springs = \"exact\", a smaller dt or \"auto\", or set "
             "run.allow_unresolved_dt = true";
      d.problems.push_back(msg.str());
    }
    if (c.contacts.enabled && c.overdamped.springs == "exact" && !friction_sub_steps_act(c) &&
        c.system.phi >= kDenseStrainStepPhi && g * d.dt > kDenseStrainStep * (1.0 + 1e-9)) {
      msg.str("");
      msg << "phi = " << c.system.phi << " without friction at " << g * d.dt
          << " strain per step: near jamming the stress comes out low, by an error first order in the step (at 1e-3, "
             "0.6-0.7 % at phi 0.57 and 0.85-1.2 % at 0.60; validation/strain_step_results.md). overdamped.strain_step = "
          << kDenseStrainStep << " keeps it within 0.5 %";
      d.notes.push_back(msg.str());
    }
    const bool linearised = c.contacts.enabled && c.overdamped.springs == "implicit";
    if (linearised) d.linearised_overlap_error = std::pow(g * d.dt, 2) / (3.0 * kPi * d.viscous_rate);
    if (linearised && !c.run.allow_unresolved_dt && d.linearised_overlap_error > kMaxLinearisedOverlapError) {
      msg.str("");
      msg << "overdamped.springs = \"implicit\" (linearised) at eta_f a g / k_n = " << d.viscous_rate << " and "
          << g * d.dt << " strain per step: a loaded contact's overlap is off by about (g dt)^2 a, "
          << d.linearised_overlap_error
          << " times its equilibrium overlap, so contact forces are that many times their load. Use "
             "overdamped.springs = \"exact\" (README: frictionless runs), overdamped.strain_step <= "
          << std::sqrt(3.0 * kPi * d.viscous_rate) << ", or set run.allow_unresolved_dt = true";
      d.problems.push_back(msg.str());
    }
    // Exact springs with friction take sub-steps of at most overdamped.friction_strain_step
    // (inertialess_step.cpp): a bound that asks for more sub-steps per step than a step may
    // take is refused here rather than at the first step.
    const double fs = c.overdamped.friction_strain_step;
    const double substeps = friction_substeps(g * d.dt, fs);
    if (friction_sub_steps_act(c) && substeps > double(kMaxInertialessSubsteps)) {
      msg.str("");
      msg << "overdamped.friction_strain_step = " << fs << " with " << g * d.dt << " strain per step asks for "
          << substeps << " sub-steps per step, more than the " << kMaxInertialessSubsteps
          << " a step may take: raise it or lower overdamped.strain_step";
      d.problems.push_back(msg.str());
    }
    return d;
  }
  if (!c.run.allow_unresolved_dt) {
    if (d.contact_steps < kMinContactSteps) {
      msg.str("");
      msg << "run.dt = " << exact_number(d.dt) << " does not resolve the contact time " << d.contact_time
          << " (" << d.contact_steps << " steps per contact; at least " << kMinContactSteps
          << " needed). Use a smaller dt or \"auto\", or set run.allow_unresolved_dt = true";
      d.problems.push_back(msg.str());
    }
    if (d.central_steps < kMinContactSteps) {
      msg.str("");
      msg << "run.dt = " << exact_number(d.dt) << " does not resolve the stiffest central law's time pi sqrt(m_eff / k) (the repulsion: k = F0 / lambda_D) = "
          << d.central_time << " (" << d.central_steps << " steps; at least " << kMinContactSteps
          << " needed). Use a smaller dt or \"auto\", or set run.allow_unresolved_dt = true";
      d.problems.push_back(msg.str());
    }
    if (d.damping_steps < kMinDampingSteps) {
      msg.str("");
      msg << "run.dt = " << exact_number(d.dt) << " exceeds the lubrication damping time " << d.damping_time
          << " (m_eff / (eta_f XA11(h_min))); explicit integration is unstable there. Use a "
             "smaller dt or \"auto\", or set run.allow_unresolved_dt = true";
      d.problems.push_back(msg.str());
    }
  }
  if (c.limits.enforce) {
    if (d.stokes > c.limits.max_stokes) {
      msg.str("");
      msg << "Stokes number St = rho g a^2 / eta_f = " << d.stokes << " exceeds limits.max_stokes = "
          << exact_number(c.limits.max_stokes) << ": inertia would no longer be negligible";
      d.problems.push_back(msg.str());
    }
    if (c.contacts.enabled && d.rate_hat > c.limits.max_rate_hat) {
      msg.str("");
      msg << "stiffness-scaled rate 2 g a / sqrt(k_n/(2 rho a)) = " << d.rate_hat
          << " exceeds limits.max_rate_hat = " << exact_number(c.limits.max_rate_hat)
          << ": particles would be too soft for the hard-sphere limit";
      d.problems.push_back(msg.str());
    }
  }
  return d;
}

std::string describe(const DerivedNumbers& d, const Config& c) {
  std::ostringstream s;
  s << "derived numbers:\n";
  if (d.overdamped) {
    s << "  integrator: overdamped (" << c.overdamped.scheme << ", " << c.overdamped.springs << " springs, "
      << c.overdamped.solver << ")\n"
      << "  viscous stiffness number eta_f a g / k_n  = " << d.viscous_rate << "\n"
      << (c.contacts.dashpot_n > 0.0 ? "  relaxation time (6 pi eta_f a + 2 gamma_n) / k_n = "
                                      : "  relaxation time 6 pi eta_f a / k_n        = ")
      << d.relaxation_time << "\n";
    if (std::isfinite(d.central_relaxation_time))
      s << "  central laws' relaxation 6 pi eta_f a / k    = " << d.central_relaxation_time << "\n";
    s << "  time step dt" << (c.run.dt > 0.0 ? " (given)" : " (auto)") << "                     = " << d.dt
      << "\n"
      << "  strain per step                           = " << 1.0 / double(d.steps_per_strain) << "\n"
      << "  steps per unit strain                     = " << d.steps_per_strain << "\n";
    if (d.linearised_overlap_error > 0.0)
      s << "  linearised springs' overlap error         = " << d.linearised_overlap_error
        << " equilibrium overlaps (refused above " << kMaxLinearisedOverlapError << ")\n";
    if (c.flow.control != "rate")
      s << "  control: " << c.flow.control << " held at "
        << (c.flow.control == "stress" ? c.flow.stress : c.flow.pressure)
        << "; the rate is solved for each step (the numbers above are for flow.rate = " << c.flow.rate
        << ", the first step's; later steps take overdamped.strain_step at the rate then)\n";
    for (const std::string& note : d.notes) s << "  note: " << note << "\n";
    return s.str();
  }
  s << "  Stokes number St = rho g a^2 / eta_f      = " << d.stokes << "\n"
    << "  stiffness-scaled rate 2ga/sqrt(k_n/2rho a) = " << d.rate_hat << "\n"
    << "  contact time pi sqrt(m_eff/k_n)           = " << d.contact_time << "\n"
    << (c.contacts.dashpot_n > 0.0 || c.contacts.dashpot_t > 0.0
            ? "  damping time (lubrication and dashpots)   = "
            : "  damping time m_eff/(eta_f XA11(h_min))    = ")
    << d.damping_time << "\n";
  if (std::isfinite(d.central_time))
    s << "  central laws' time pi sqrt(m_eff/k)       = " << d.central_time << "\n";
  s << "  time step dt" << (c.run.dt > 0.0 ? " (given)" : " (auto)") << "                     = "
    << d.dt << "\n"
    << "  contact time / dt                         = " << d.contact_steps << "\n"
    << "  damping time / dt                         = " << d.damping_steps << "\n"
    << "  steps per unit strain                     = " << d.steps_per_strain << "\n";
  return s.str();
}

}  // namespace rheodem
