// Run configuration: plain data with the paper's values as defaults, read from a
// TOML file plus `--set section.key=value` overrides. Every field is checked on
// entry; a bad field is reported with its origin (file and line, or the --set
// argument), the key, the value and what was expected. Nothing is clamped.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/constants.hpp"
#include "core/vec3.hpp"

namespace rheodem {

struct Config {
  struct System {
    int N = paper::kShearParticles;
    double phi = 0.45;
    double radius_ratio = paper::kRadiusRatio;
    double radius = paper::kSmallRadius;  // a, the small radius
    double density = paper::kDensity;
    std::uint64_t seed = 1;
    // A state written by `rheodem init`, or a checkpoint of another run (the new run
    // continues from its particles and contacts in a new flow, strain from 0); empty: create one.
    std::string initial_state;
    // Starting cell of a new packing: "auto" (cube for shear; for other flows the shape whose
    // smallest length over the whole run is largest), "cube", "window_cube" (a cube at the
    // middle of run.window), or explicit relative lengths [lx, ly, lz].
    std::string box = "auto";
    Vec3 box_aspect{1.0, 1.0, 1.0};
  } system;

  struct Fluid {
    double eta_f = paper::kFluidViscosity;
  } fluid;

  struct Contacts {
    bool enabled = true;
    double k_n = paper::kNormalStiffness;
    double kt_over_kn = paper::kTangentialRatio;
    double mu = paper::kFriction;
    // Contact dashpots (force per unit relative velocity; not in the paper's model):
    // forces/contact.hpp.
    double dashpot_n = 0.0;
    double dashpot_t = 0.0;
    // Rolling resistance (forces/rolling_resistance.hpp; not in the paper's model): the
    // rolling stiffness k_r / k_n (0: none) and the limit mu_r.
    double kr_over_kn = 0.0;
    double mu_roll = 0.0;
  } contacts;

  struct Lubrication {
    bool enabled = true;
    double h_cut = paper::kLubricationCutoff;  // in units of a
    double h_min = paper::kLubricationMinGap;  // in units of a
  } lubrication;

  // Screened electrostatic repulsion F0 exp(-h / lambda_D) (forces/repulsion.hpp; not in
  // the paper's model, off by default).
  struct Repulsion {
    bool enabled = false;
    double f0 = 0.0;             // F0, the force at contact (absolute units, like k_n)
    double debye_length = 0.02;  // lambda_D in units of a
    double h_cut = 0.2;          // the largest gap it acts at, in units of a
  } repulsion;

  struct Flow {
    std::string type = "shear";  // shear, planar, uniaxial, biaxial, general
    double rate = paper::kShearRate;
    Mat3 gradient;               // general: velocity gradient per unit rate (traceless)
    // Periodic boundaries (box/boundaries.hpp): "auto" (Lees-Edwards for shear, a deforming
    // cell otherwise), "lees-edwards", "deforming", "kraynik-reinelt" (planar extension,
    // unbounded strain), "generalised-kraynik-reinelt" (any diagonal flow, unbounded).
    std::string boundaries = "auto";
    // What the run holds fixed (overdamped/stress_control.hpp): "rate" (the rate above), or
    // "stress" / "pressure" (run.integrator = "overdamped" only): the flow's scalar stress
    // (sigma_xy in shear, sigma_zz - sigma_xx in uniaxial extension, ...; the stress whose
    // ratio to the rate is the viscosity) or the pressure -tr(sigma)/3 is held at
    // flow.stress / flow.pressure and the rate solved for at every step. flow.rate is then
    // the rate the first step's time step is chosen for (and the one the derived numbers
    // are printed for).
    std::string control = "rate";
    double stress = 0.0;
    double pressure = 0.0;
  } flow;

  struct Run {
    // "verlet": velocity-Verlet with particle inertia (the paper's method); "overdamped":
    // the inertialess force balance solved for the velocities each step ([overdamped]).
    std::string integrator = "verlet";
    double strain = 5.0;
    double dt = 0.0;              // 0: automatic
    double contact_steps = 50.0;  // automatic dt resolves the contact time in this many steps
    double damping_fraction = 0.5;  // automatic dt is at most this fraction of the damping time
    bool allow_unresolved_dt = false;
    bool end_at_box_limit = false;  // end (not refuse) a run whose cell would get too thin
    double window_start = paper::kWindowStart;
    double window_end = paper::kWindowEnd;
    double max_overlap = 0.1;     // stop when an overlap exceeds this fraction of the smaller radius
    int threads = 0;              // 0: OpenMP default
    std::string pin_threads = "auto";  // "auto", "yes" or "no" (sim/thread_affinity.hpp)
  } run;

  // The inertialess integrator (run.integrator = "overdamped"; overdamped/scheme.hpp).
  struct Overdamped {
    std::string scheme = "midpoint";  // "euler" or "midpoint" (second order)
    std::string solver = "pcg";       // "pcg" or "cholmod"
    double tolerance = 1e-6;          // pcg: relative residual of the force balance
    // contact springs "implicit" (linearised in the matrix), "exact" (implicit, with the
    // contact forces at the step's end by Newton iterations) or "explicit"
    std::string springs = "implicit";
    double strain_step = 1e-3;        // automatic dt: this strain per step (at the fastest rate)
    // a step whose fastest particle would move more than this (units of a) relative to the
    // flow is split into sub-steps; 0: never
    double max_displacement = 0.01;
    // with friction and exact springs, the largest strain of a sub-step; 0: no bound
    // (bench/LOG.md, nineteenth round: longer frictional steps are as accurate, but their
    // Newton iterations fail and halve them, which costs more)
    double friction_strain_step = 6.25e-5;
    // automatic dt with explicit springs: at most this fraction of 6 pi eta_f a / k_n
    // (bench/README.md: results unchanged up to 10, silently wrong from 20)
    double explicit_fraction = 1.0;
  } overdamped;

  struct Neighbours {
    double skin = 0.05; // in units of a (bench/LOG.md: thinner lists, rare rebuilds)
    bool sort = true;   // re-sort particles in space at each rebuild (cache locality)
  } neighbours;

  struct Limits {
    bool enforce = true;
    double max_stokes = 0.1;
    double max_rate_hat = 1e-3;
  } limits;

  struct Init {
    double overlap_tolerance = 1e-4;  // fraction of the smaller radius of a pair
    int max_iterations = 200000;
  } init;

  struct Output {
    std::string dir;  // unset: results/<the configuration file's stem> (results/defaults without one)
    double interval = 0.01;            // strain between time-series rows
    double dump_interval = 0.0;        // strain between trajectory frames (0: none)
    double checkpoint_interval = 0.5;  // strain between checkpoints (0: only at the end)
  } output;

  // A flow protocol ([[protocol]] tables, sim/protocol.hpp): segments run in order, each
  // steady (flow, rate (default flow.rate), strain) or oscillatory (flow, amplitude gamma0,
  // frequency omega (angular, per unit time), cycles). run.strain becomes their total,
  // flow.type the first segment's flow. Empty: one steady segment of [flow] for run.strain.
  struct Segment {
    std::string flow;
    Mat3 gradient;                   // general only, per unit rate
    double rate = 0.0;               // steady; 0 before defaults are applied
    double strain = 0.0;             // steady
    std::string boundaries = "auto";
    bool oscillatory = false;
    double amplitude = 0.0, frequency = 0.0, cycles = 0.0;
    std::string origin;              // file:line of the segment, for messages
  };
  std::vector<Segment> protocol;

  std::string source;  // where it came from, for messages and the summary
};

class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<std::string> messages);
  const std::vector<std::string>& messages() const { return messages_; }

 private:
  std::vector<std::string> messages_;
};

// Reads a file (empty path: defaults only) and applies overrides "section.key=value".
// Throws ConfigError listing every problem found. A directory, or a file larger than
// kMaxConfigBytes, is refused before it is read.
inline constexpr std::size_t kMaxConfigBytes = std::size_t(1) << 20;
Config load_config(const std::string& path, const std::vector<std::string>& overrides);

// The same from TOML text (for tests); `name` stands in for the file name.
Config parse_config(const std::string& text, const std::string& name,
                    const std::vector<std::string>& overrides);

// The shortest decimal that reads back as the same double (0.7000001, not 0.7): how
// values are echoed in messages.
std::string exact_number(double v);

// A TOML literal of a string, escaped so that it reads back as exactly that string (for
// `--set key=value` arguments built from paths and sweep values).
std::string toml_string(const std::string& s);

// A TOML rendering of every field, as resolved (written next to the results).
std::string to_toml(const Config& c);

// Every key the reader knows, "section.key", sorted (the [[protocol]] tables' keys aside):
// the README's key table lists exactly these (tests/config/test_config.cpp checks it).
std::vector<std::string> configuration_keys();

}  // namespace rheodem
