#include "config/config_keys.hpp"

#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

namespace rheodem {

namespace {
using Kind = ConfigKey::Kind;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Largest volume fraction a random packing of bidisperse spheres reaches by relaxation
// (above random close packing ~0.65 it keeps finite overlaps).
constexpr double kMaxPackingFraction = 0.70;

#define RHEODEM_FIELD(T, path) static_cast<T& (*)(Config&)>([](Config& c) -> T& { return c.path; })

ConfigKey real(std::string name, double lo, double hi, bool lo_open, bool hi_open, std::string expected,
               std::string meaning, ConfigKey::Field field) {
  ConfigKey k;
  k.name = std::move(name);
  k.kind = Kind::real;
  k.lo = lo, k.hi = hi, k.lo_open = lo_open, k.hi_open = hi_open;
  k.expected = std::move(expected);
  k.meaning = std::move(meaning);
  k.field = field;
  return k;
}
ConfigKey positive(std::string name, std::string expected, std::string meaning, ConfigKey::Field field) {
  return real(std::move(name), 0.0, kInf, true, true, std::move(expected), std::move(meaning), field);
}
ConfigKey non_negative(std::string name, std::string expected, std::string meaning, ConfigKey::Field field) {
  return real(std::move(name), 0.0, kInf, false, true, std::move(expected), std::move(meaning), field);
}
ConfigKey integer(std::string name, long long lo, long long hi, std::string expected, std::string meaning,
                  ConfigKey::Field field) {
  ConfigKey k = real(std::move(name), 0.0, kInf, false, false, std::move(expected), std::move(meaning), field);
  k.kind = Kind::integer;
  k.int_lo = lo;
  k.int_hi = hi;
  return k;
}
ConfigKey boolean(std::string name, std::string meaning, ConfigKey::Field field) {
  ConfigKey k;
  k.name = std::move(name);
  k.kind = Kind::boolean;
  k.meaning = std::move(meaning);
  k.field = field;
  return k;
}
ConfigKey text(std::string name, std::string meaning, ConfigKey::Field field) {
  ConfigKey k = boolean(std::move(name), std::move(meaning), field);
  k.kind = Kind::text;
  return k;
}
ConfigKey choice(std::string name, std::vector<std::string> choices, std::string meaning, ConfigKey::Field field) {
  ConfigKey k = boolean(std::move(name), std::move(meaning), field);
  k.kind = Kind::choice;
  k.choices = std::move(choices);
  return k;
}
ConfigKey optional_law(ConfigKey k) {
  k.optional_law = true;
  return k;
}
ConfigKey special(std::string name, std::string meaning) {
  ConfigKey k;
  k.name = std::move(name);
  k.meaning = std::move(meaning);
  return k;
}

std::vector<ConfigKey> make_table() {
  return {
      integer("system.N", 2, 100000000, "the number of particles", "number of particles (even: equal numbers of each size)",
              RHEODEM_FIELD(int, system.N)),
      real("system.phi", 0.0, kMaxPackingFraction, true, false, "a volume fraction a random bidisperse packing can reach,",
           "volume fraction", RHEODEM_FIELD(double, system.phi)),
      real("system.radius_ratio", 1.0, 10.0, false, false, "the large-to-small radius ratio",
           "large radius / a (equal numbers of each)", RHEODEM_FIELD(double, system.radius_ratio)),
      positive("system.radius", "the small radius a", "the small radius a", RHEODEM_FIELD(double, system.radius)),
      positive("system.density", "the particle density", "rho", RHEODEM_FIELD(double, system.density)),
      integer("system.seed", 0, std::numeric_limits<long long>::max(), "a random seed",
              "the packing's random seed", RHEODEM_FIELD(std::uint64_t, system.seed)),
      text("system.initial_state",
           "a file from `rheodem init`, or another run's `checkpoint.bin` to continue its particles and contacts in a "
           "new flow from strain 0; empty: make one",
           RHEODEM_FIELD(std::string, system.initial_state)),
      special("system.box", "\"auto\", \"cube\", \"window_cube\" or relative lengths [lx, ly, lz]"),
      positive("fluid.eta_f", "the fluid viscosity", "the fluid viscosity eta_f", RHEODEM_FIELD(double, fluid.eta_f)),
      special("fluid.stokes", "St = rho g a^2/eta_f instead of eta_f (sets it)"),
      boolean("contacts.enabled", "contact forces on or off", RHEODEM_FIELD(bool, contacts.enabled)),
      positive("contacts.k_n", "the normal stiffness", "the normal stiffness", RHEODEM_FIELD(double, contacts.k_n)),
      special("contacts.rate_hat",
              "the stiffness-scaled rate 2 g a / sqrt(k_n/(2 rho a)) instead of k_n (sets it)"),
      non_negative("contacts.kt_over_kn", "the stiffness ratio k_t/k_n", "k_t / k_n",
                   RHEODEM_FIELD(double, contacts.kt_over_kn)),
      non_negative("contacts.mu", "the friction coefficient", "the friction coefficient",
                   RHEODEM_FIELD(double, contacts.mu)),
      non_negative("contacts.dashpot_n", "the normal dashpot (force per unit velocity)",
                   "a normal contact dashpot, force per unit normal velocity (not in the paper's model): explicit in "
                   "Verlet, which shortens its step to half its damping time; in the overdamped matrix, where it "
                   "slows a contact's relaxation so explicit springs take longer steps",
                   RHEODEM_FIELD(double, contacts.dashpot_n)),
      non_negative("contacts.dashpot_t", "the tangential dashpot (force per unit velocity)",
                   "the tangential contact dashpot, force per unit slip velocity (as `contacts.dashpot_n`)",
                   RHEODEM_FIELD(double, contacts.dashpot_t)),
      optional_law(non_negative("contacts.kr_over_kn", "the rolling stiffness ratio k_r/k_n",
                   "rolling resistance (not in the paper's model; 0: off): a rolling spring k_r = kr_over_kn k_n on "
                   "the rolling velocity R (W1 - W2) x n, R = a1 a2/(a1 + a2), its couple R n x (-k_r xi), as "
                   "LAMMPS's granular `rolling sds` without its dashpot (`src/forces/rolling_resistance.hpp`)",
                   RHEODEM_FIELD(double, contacts.kr_over_kn))),
      optional_law(non_negative("contacts.mu_roll", "the rolling resistance's limit mu_r",
                   "the rolling spring's limit k_r abs(xi) <= mu_roll k_n delta (required > 0 with rolling resistance)",
                   RHEODEM_FIELD(double, contacts.mu_roll))),
      boolean("lubrication.enabled", "lubrication on or off", RHEODEM_FIELD(bool, lubrication.enabled)),
      positive("lubrication.h_cut", "the cutoff gap in units of a", "the cutoff gap, units of a",
               RHEODEM_FIELD(double, lubrication.h_cut)),
      positive("lubrication.h_min", "the regularisation gap in units of a", "the regularisation gap, units of a",
               RHEODEM_FIELD(double, lubrication.h_min)),
      optional_law(boolean("repulsion.enabled",
              "a screened electrostatic repulsion F0 exp(-h/lambda_D) n between surfaces a gap h apart, F0 n in "
              "contact (not in the paper's model; as in Mari, Seto, Morris and Denn's shear-thickening model; "
              "`src/forces/repulsion.hpp`)",
              RHEODEM_FIELD(bool, repulsion.enabled))),
      optional_law(non_negative("repulsion.F0", "the repulsive force at contact",
                   "the repulsion at contact, absolute units like `contacts.k_n` (required > 0 when enabled)",
                   RHEODEM_FIELD(double, repulsion.f0))),
      optional_law(positive("repulsion.debye_length", "the screening length in units of a", "lambda_D, units of a",
               RHEODEM_FIELD(double, repulsion.debye_length))),
      optional_law(positive("repulsion.h_cut", "the largest gap it acts at, in units of a", "the largest gap it acts at, units of a",
               RHEODEM_FIELD(double, repulsion.h_cut))),
      choice("flow.type", {"shear", "planar", "uniaxial", "biaxial", "general"},
             "\"shear\", \"planar\", \"uniaxial\", \"biaxial\", \"general\"", RHEODEM_FIELD(std::string, flow.type)),
      positive("flow.rate", "the deformation rate g", "g", RHEODEM_FIELD(double, flow.rate)),
      special("flow.gradient", "general flows only: the 3x3 traceless velocity gradient per unit rate"),
      choice("flow.boundaries", {"auto", "lees-edwards", "deforming", "kraynik-reinelt", "generalised-kraynik-reinelt"},
             "\"auto\": Lees-Edwards for shear, a deforming cell otherwise; \"lees-edwards\", \"deforming\", "
             "\"kraynik-reinelt\" (planar, unbounded strain), \"generalised-kraynik-reinelt\" (any diagonal flow, "
             "unbounded strain)",
             RHEODEM_FIELD(std::string, flow.boundaries)),
      choice("flow.control", {"rate", "stress", "pressure"},
             "\"rate\"; \"stress\" or \"pressure\": overdamped only, the rate is solved for (below)",
             RHEODEM_FIELD(std::string, flow.control)),
      special("flow.stress", "the flow's scalar stress held by `flow.control` = \"stress\""),
      special("flow.pressure", "the pressure held by `flow.control` = \"pressure\""),
      choice("run.integrator", {"verlet", "overdamped"},
             "\"verlet\": velocity-Verlet with inertia, the paper's method; \"overdamped\": the inertialess force "
             "balance (below)",
             RHEODEM_FIELD(std::string, run.integrator)),
      positive("run.strain", "the total strain", "the total strain", RHEODEM_FIELD(double, run.strain)),
      boolean("run.end_at_box_limit",
              "false: refuse a run whose cell would get thinner than 2 list ranges; true: end it there",
              RHEODEM_FIELD(bool, run.end_at_box_limit)),
      special("run.dt", "\"auto\" or a time step"),
      real("run.contact_steps", 10.0, kInf, false, true, "time steps per contact time for the automatic time step,",
           "an automatic dt resolves the contact time in this many steps", RHEODEM_FIELD(double, run.contact_steps)),
      real("run.damping_fraction", 0.0, 1.0, true, false, "the automatic time step as a fraction of the damping time,",
           "an automatic dt is at most this fraction of the lubrication damping time",
           RHEODEM_FIELD(double, run.damping_fraction)),
      boolean("run.allow_unresolved_dt", "run a dt that resolves neither (a study of the step)",
              RHEODEM_FIELD(bool, run.allow_unresolved_dt)),
      special("run.window", "the steady averaging window [start, end], strain"),
      real("run.max_overlap", 0.0, 1.0, true, false, "the overlap (fraction of the smaller radius) that stops the run,",
           "the largest overlap a run accepts, fraction of the smaller radius", RHEODEM_FIELD(double, run.max_overlap)),
      integer("run.threads", 0, 4096, "the OpenMP thread count (0: default)", "OpenMP threads (0: OpenMP's default)",
              RHEODEM_FIELD(int, run.threads)),
      choice("run.pin_threads", {"auto", "yes", "no"},
             "\"auto\": pin each thread to its own CPU when the run uses every CPU the process may; \"yes\": "
             "whenever there are enough CPUs; \"no\"; OMP_PROC_BIND / OMP_PLACES in the environment take precedence",
             RHEODEM_FIELD(std::string, run.pin_threads)),
      choice("overdamped.scheme", {"euler", "midpoint"}, "\"midpoint\" or \"euler\"",
             RHEODEM_FIELD(std::string, overdamped.scheme)),
      choice("overdamped.springs", {"implicit", "explicit", "exact"},
             "\"implicit\": contact stiffness times dt in the matrix, stable at any step, but the contact forces are "
             "those of the linearised law; \"exact\": implicit, with the contact forces at the step's end as the "
             "step makes them, by Newton iterations (below); \"explicit\"",
             RHEODEM_FIELD(std::string, overdamped.springs)),
      choice("overdamped.solver", {"pcg", "cholmod"}, "\"pcg\" or \"cholmod\"",
             RHEODEM_FIELD(std::string, overdamped.solver)),
      real("overdamped.tolerance", 0.0, 0.1, true, false, "the relative residual of the force balance (pcg),",
           "the pcg relative residual", RHEODEM_FIELD(double, overdamped.tolerance)),
      real("overdamped.strain_step", 0.0, 1.0, true, false, "the strain per step of the automatic time step,",
           "an automatic dt gives this strain per step, the largest", RHEODEM_FIELD(double, overdamped.strain_step)),
      real("overdamped.max_displacement", 0.0, 1.0, false, false,
           "the largest displacement per (sub-)step relative to the flow, in units of a (0: no sub-steps),",
           "the largest displacement relative to the flow per sub-step, units of a (0: no sub-steps)",
           RHEODEM_FIELD(double, overdamped.max_displacement)),
      real("overdamped.friction_strain_step", 0.0, 1.0, false, false,
           "with friction and exact springs, the largest strain of a sub-step (0: no bound; longer frictional "
           "sub-steps are as accurate but their Newton iterations fail and halve them, which costs more),",
           "with friction and exact springs, the largest strain per sub-step (0: no bound)",
           RHEODEM_FIELD(double, overdamped.friction_strain_step)),
      real("overdamped.explicit_fraction", 0.0, 5.0, true, false,
           "the automatic time step with explicit springs, as a fraction of 6 pi eta_f a / k_n,",
           "an automatic dt with explicit springs, as a fraction of 6 pi eta_f a / k_n (more than 5 is refused)",
           RHEODEM_FIELD(double, overdamped.explicit_fraction)),
      positive("neighbours.skin", "the Verlet skin in units of a", "the list's skin, units of a",
               RHEODEM_FIELD(double, neighbours.skin)),
      boolean("neighbours.sort", "re-sort particles in space at each list rebuild", RHEODEM_FIELD(bool, neighbours.sort)),
      boolean("limits.enforce", "refuse St and rate_hat beyond the limits below", RHEODEM_FIELD(bool, limits.enforce)),
      positive("limits.max_stokes", "the largest accepted Stokes number", "the largest St",
               RHEODEM_FIELD(double, limits.max_stokes)),
      positive("limits.max_rate_hat", "the largest accepted stiffness-scaled rate", "the largest stiffness-scaled rate",
               RHEODEM_FIELD(double, limits.max_rate_hat)),
      real("init.overlap_tolerance", 0.0, 1.0, true, false,
           "the relaxation target overlap (fraction of the smaller radius),",
           "the packing's largest overlap, fraction of the smaller radius", RHEODEM_FIELD(double, init.overlap_tolerance)),
      integer("init.max_iterations", 1, 1000000000, "the relaxation iteration limit", "the packing's iterations at most",
              RHEODEM_FIELD(int, init.max_iterations)),
      text("output.dir",
           "the results directory (unset: `results/<the configuration file's stem>`, `results/defaults` without one)",
           RHEODEM_FIELD(std::string, output.dir)),
      positive("output.interval", "the strain between time-series rows", "strain between time-series rows",
               RHEODEM_FIELD(double, output.interval)),
      non_negative("output.dump_interval", "the strain between trajectory frames (0: none)",
                   "strain between trajectory frames (0: none)", RHEODEM_FIELD(double, output.dump_interval)),
      non_negative("output.checkpoint_interval", "the strain between checkpoints (0: only at the end)",
                   "strain between checkpoints (0: only at the end)", RHEODEM_FIELD(double, output.checkpoint_interval)),
  };
}
#undef RHEODEM_FIELD
}  // namespace

const std::vector<ConfigKey>& config_keys() {
  static const std::vector<ConfigKey> table = make_table();
  return table;
}

const ConfigKey& config_key(std::string_view name) {
  for (const ConfigKey& k : config_keys())
    if (k.name == name) return k;
  throw std::out_of_range("no configuration key " + std::string(name));
}

std::string optional_law_signature(const Config& c) {
  const toml::table now = toml::parse(to_toml(c)), defaults = toml::parse(to_toml(Config{}));
  std::string out;
  for (const ConfigKey& k : config_keys()) {
    if (!k.optional_law) continue;
    const toml::node* a = now.at_path(k.name).node();
    const toml::node* b = defaults.at_path(k.name).node();
    std::ostringstream va, vb;
    if (a) a->visit([&](auto&& v) { va << v; });
    if (b) b->visit([&](auto&& v) { vb << v; });
    if (va.str() != vb.str()) out += " " + k.name + "=" + va.str();
  }
  return out;
}

namespace {
// A value as the README shows it: numbers by their shortest exact decimal, strings quoted,
// arrays bracketed; — for none (or an empty string).
std::string readable_value(const toml::node* node) {
  if (!node || (node->is_string() && node->as_string()->get().empty())) return "—";
  if (node->is_string()) return "\"" + node->as_string()->get() + "\"";
  if (node->is_boolean()) return node->as_boolean()->get() ? "true" : "false";
  if (node->is_integer()) return std::to_string(node->as_integer()->get());
  if (node->is_floating_point()) return exact_number(node->as_floating_point()->get());
  if (const toml::array* a = node->as_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < a->size(); ++i) out += (i ? ", " : "") + readable_value(a->get(i));
    return out + "]";
  }
  throw std::logic_error("readable_value: a value of a kind no key has");
}
}  // namespace

std::string markdown_key_table() {
  const toml::table defaults = toml::parse(to_toml(Config{}));
  std::ostringstream out;
  out << "| key | default | what it sets |\n|---|---|---|\n";
  for (const ConfigKey& k : config_keys()) {
    const toml::node* sec = defaults.get(k.section());
    const toml::node* node = sec && sec->is_table() ? sec->as_table()->get(k.key()) : nullptr;
    out << "| `" << k.name << "` | " << readable_value(node) << " | " << k.meaning << " |\n";
  }
  return out.str();
}

}  // namespace rheodem
