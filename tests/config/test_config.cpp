// Every class of configuration error produces a message naming where it came from,
// the key, the value and what was expected; derived-number checks refuse unresolved
// time steps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "config/config.hpp"
#include "config/config_keys.hpp"
#include "core/constants.hpp"
#include "config/derived.hpp"

using namespace rheodem;

namespace {
std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse_config(text, "case.toml", overrides);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
#define EXPECT_HAS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "message: " << haystack
}  // namespace

TEST(Config, DefaultsAreThePapersValues) {
  const Config c = parse_config("", "case.toml", {});
  EXPECT_EQ(c.system.N, 12000);
  EXPECT_EQ(c.system.radius, 0.5);
  EXPECT_EQ(c.system.radius_ratio, 1.4);
  EXPECT_EQ(c.fluid.eta_f, 0.1);
  EXPECT_EQ(c.flow.rate, 0.001);
  EXPECT_EQ(c.contacts.k_n, 50000.0);
  EXPECT_DOUBLE_EQ(c.contacts.kt_over_kn, 2.0 / 7.0);
  EXPECT_EQ(c.lubrication.h_cut, 0.05);
  EXPECT_EQ(c.lubrication.h_min, 0.001);
  EXPECT_EQ(c.run.window_start, 1.0);
  EXPECT_EQ(c.run.window_end, 4.5);
  const DerivedNumbers d = derive(c);
  EXPECT_NEAR(d.stokes, 0.0025, 1e-15);      // rho g a^2 / eta_f
  EXPECT_NEAR(d.rate_hat, 4.472e-6, 1e-9);   // < 1e-5 as in the paper
  EXPECT_TRUE(d.problems.empty());
}

TEST(Config, FileValuesAndOverridesApply) {
  const Config c = parse_config("[system]\nN = 100\nphi = 0.5\n[contacts]\nmu = 0.0\n", "case.toml",
                                {"system.phi=0.52", "flow.type=shear", "run.dt=1e-4"});
  EXPECT_EQ(c.system.N, 100);
  EXPECT_EQ(c.system.phi, 0.52);
  EXPECT_EQ(c.contacts.mu, 0.0);
  EXPECT_EQ(c.run.dt, 1e-4);
}

// The contact time pi sqrt(m_eff / k) of the smallest pair takes the stiffer spring: k_n at
// the paper's k_t = 2/7 k_n, k_t where a configuration makes it the stiffer.
TEST(Config, TheStifferSpringSetsTheContactTime) {
  const double a = 0.5, m_eff = 0.5 * 4.0 / 3.0 * kPi * a * a * a;
  const DerivedNumbers paper = derive(parse_config("", "case.toml", {}));
  EXPECT_NEAR(paper.contact_time, kPi * std::sqrt(m_eff / 50000.0), 1e-15);
  const DerivedNumbers stiff_t = derive(parse_config("[contacts]\nkt_over_kn = 4.0\n", "case.toml", {}));
  EXPECT_NEAR(stiff_t.contact_time, kPi * std::sqrt(m_eff / 200000.0), 1e-15);
  EXPECT_NEAR(paper.contact_time / stiff_t.contact_time, 2.0, 1e-12);
}

TEST(Config, EachConfigurationHasItsOwnDefaultOutputDirectory) {
  EXPECT_EQ(parse_config("", "cases/phi055_mu1.toml", {}).output.dir, "results/phi055_mu1");
  EXPECT_EQ(parse_config("", "(defaults)", {}).output.dir, "results/defaults");
  EXPECT_EQ(parse_config("[output]\ndir = \"here\"\n", "cases/a.toml", {}).output.dir, "here");
}

TEST(Config, ValuesAreEchoedWithAllTheirDigits) {
  EXPECT_HAS(error_of("[system]\nphi = 0.7000001\n"), "system.phi = 0.7000001:");
}

TEST(Config, UnknownKeyNamesFileLineAndSuggests) {
  const std::string m = error_of("[system]\nN = 100\nphy = 0.5\n");
  EXPECT_HAS(m, "case.toml:3");
  EXPECT_HAS(m, "unknown key 'system.phy'");
  EXPECT_HAS(m, "did you mean 'system.phi'");
}

TEST(Config, UnknownSectionAndUnknownOverride) {
  EXPECT_HAS(error_of("[sytem]\nN = 100\n"), "unknown section [sytem]");
  EXPECT_HAS(error_of("", {"run.strian=3"}), "--set run.strian=3: unknown key 'run.strian'");
}

TEST(Config, WrongTypeIsReported) {
  const std::string m = error_of("[system]\nN = \"many\"\n");
  EXPECT_HAS(m, "case.toml:2: system.N = \"many\": expected");
  EXPECT_HAS(m, "got a string");
  EXPECT_HAS(error_of("[lubrication]\nenabled = 1\n"), "true or false, got an integer");
}

TEST(Config, OutOfRangeIsReportedNotClamped) {
  EXPECT_HAS(error_of("[contacts]\nmu = -0.5\n"), "case.toml:2: contacts.mu = -0.5: expected");
  EXPECT_HAS(error_of("[system]\nN = 101\n"), "expected an even number");
  EXPECT_HAS(error_of("", {"flow.rate=0"}), "--set flow.rate=0: flow.rate = 0: expected");
  EXPECT_HAS(error_of("[lubrication]\nh_min = 0.1\n"), "below lubrication.h_cut");
  EXPECT_HAS(error_of("[run]\nwindow = [4.5, 1.0]\n"), "run.window");
}

// The optional laws (not in the paper's model): refused without what makes them act, and their
// stiffness in the time step: the repulsion's time pi sqrt(m_eff lambda_D / F0) resolved as
// the contact's, a rolling spring stiffer than k_n setting the contact time.
TEST(Config, OptionalPairLawsNeedTheirParametersAndBoundTheTimeStep) {
  EXPECT_HAS(error_of("[repulsion]\nenabled = true\n"), "repulsion.F0 = 0: expected a positive force");
  EXPECT_HAS(error_of("[contacts]\nkr_over_kn = 0.5\n"), "contacts.mu_roll = 0: expected a positive limit");
  const Config plain = parse_config("", "case.toml", {});
  const Config strong = parse_config("[repulsion]\nenabled = true\nF0 = 1e4\ndebye_length = 0.01\n", "case.toml", {});
  const double m_eff = 0.5 * 4.0 / 3.0 * kPi * 0.125, k_r = 1e4 / (0.01 * 0.5);
  EXPECT_NEAR(derive(strong).central_time, kPi * std::sqrt(m_eff / k_r), 1e-15);
  EXPECT_NEAR(derive(strong).dt, derive(strong).central_time / 50.0, 0.02 * derive(strong).dt);  // shortened to fit rows
  EXPECT_LT(derive(strong).dt, 0.5 * derive(plain).dt);
  const Config rolling = parse_config("[contacts]\nkr_over_kn = 4.0\nmu_roll = 0.1\n", "case.toml", {});
  EXPECT_NEAR(derive(rolling).contact_time, 0.5 * derive(plain).contact_time, 1e-15);  // 4 k_n: half the time
  // The inertialess step takes the repulsion explicitly unless springs are exact: dt bounded.
  const Config od = parse_config(
      "[run]\nintegrator = \"overdamped\"\n[overdamped]\nsprings = \"implicit\"\n[repulsion]\nenabled = true\n"
      "F0 = 1.0\n[contacts]\nk_n = 500.0\n[limits]\nenforce = false\n",
      "case.toml", {});
  EXPECT_LE(derive(od).dt, derive(od).central_relaxation_time * 1.0000001);
}

namespace {
// The README's key table, header included, as it stands in the file.
std::string readme_key_table() {
  std::ifstream in(std::string(RHEODEM_SOURCE_DIR) + "/README.md");
  std::string line, table;
  bool inside = false;
  while (std::getline(in, line)) {
    if (line.rfind("| key | default |", 0) == 0) inside = true;
    if (!inside) continue;
    if (line.empty() || line[0] != '|') break;
    table += line + "\n";
  }
  return table;
}
}  // namespace

// Every key is described once, in config_keys.hpp: the table holds every key the reader
// asks for and no other, and the README's key table is the one generated from it
// (`rheodem keys` prints it), defaults included.
TEST(Config, TheKeyTableHoldsEveryKeyAndTheReadmeShowsIt) {
  std::set<std::string> table;
  for (const ConfigKey& k : config_keys()) EXPECT_TRUE(table.insert(k.name).second) << k.name << " twice";
  const std::vector<std::string> known = configuration_keys();
  for (const std::string& k : known) EXPECT_TRUE(table.count(k)) << k << " is read but not in config_keys()";
  EXPECT_EQ(table.size(), known.size());
  EXPECT_EQ(readme_key_table(), markdown_key_table())
      << "README.md's key table is not the generated one; replace it with the output of `rheodem keys`";
  // The generated defaults are the program's: a few by hand.
  const std::string md = markdown_key_table();
  EXPECT_NE(md.find("| `system.N` | 12000 |"), std::string::npos);
  EXPECT_NE(md.find("| `run.window` | [1, 4.5] |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `contacts.kt_over_kn` | 0.2857142857142857 |"), std::string::npos);  // 2/7
  EXPECT_NE(md.find("| `overdamped.springs` | \"implicit\" |"), std::string::npos);
  EXPECT_NE(md.find("| `fluid.stokes` | — |"), std::string::npos);
}

// The optional laws' keys are part of a run's identity only where they differ from their
// defaults: the paper's model's signature (and so every older checkpoint's) is unchanged.
TEST(Config, OptionalLawsEnterTheSignatureOnlyWhereUsed) {
  EXPECT_EQ(optional_law_signature(Config{}), "");
  EXPECT_EQ(optional_law_signature(parse_config("[contacts]\nmu = 0.0\n", "case.toml", {})), "");
  const std::string rep =
      optional_law_signature(parse_config("[repulsion]\nenabled = true\nF0 = 0.25\n", "case.toml", {}));
  EXPECT_EQ(rep, " repulsion.enabled=true repulsion.F0=0.25");
  const std::string roll = optional_law_signature(
      parse_config("[contacts]\nkr_over_kn = 0.5\nmu_roll = 0.125\n", "case.toml", {}));
  EXPECT_EQ(roll, " contacts.kr_over_kn=0.5 contacts.mu_roll=0.125");
}

// The resolved TOML reads back as the same configuration, key by key through the table.
TEST(Config, ResolvedTomlReadsBackAsTheSameConfiguration) {
  const Config c = parse_config("[system]\nN = 300\nseed = 9007199254740993\nbox = [1.0, 2.0, 1.5]\n[contacts]\nmu = 0.3\n"
                                "[flow]\ntype = \"uniaxial\"\n[run]\ndt = 0.0001\nwindow = [0.5, 1.5]\n",
                                "case.toml", {});
  const Config back = parse_config(to_toml(c), "resolved.toml", {});
  EXPECT_EQ(to_toml(back), to_toml(c));
  EXPECT_EQ(back.system.seed, 9007199254740993ull);
  EXPECT_EQ(back.system.box_aspect.y, 2.0);
  EXPECT_EQ(back.run.window_start, 0.5);
  EXPECT_EQ(back.run.dt, 0.0001);
  EXPECT_EQ(back.contacts.mu, 0.3);
}

TEST(Config, UnreachableVolumeFraction) {
  const std::string m = error_of("[system]\nphi = 0.8\n");
  EXPECT_HAS(m, "case.toml:2: system.phi = 0.8");
  EXPECT_HAS(m, "random bidisperse packing can reach");
}

TEST(Config, SyntaxErrorsAndBadOverridesNameTheirOrigin) {
  EXPECT_HAS(error_of("[system]\nN = = 3\n"), "case.toml:2");
  EXPECT_HAS(error_of("", {"phi=0.5"}), "--set phi=0.5: expected section.key=value");
  EXPECT_HAS(error_of("", {"system.phi"}), "--set system.phi: expected section.key=value");
}

TEST(Config, AlternativeParametrisationsAndTheirConflicts) {
  const Config c = parse_config("[fluid]\nstokes = 0.01\n[contacts]\nrate_hat = 1e-4\n", "case.toml", {});
  const DerivedNumbers d = derive(c);
  EXPECT_NEAR(d.stokes, 0.01, 1e-14);
  EXPECT_NEAR(d.rate_hat, 1e-4, 1e-16);
  EXPECT_HAS(error_of("[fluid]\neta_f = 0.1\nstokes = 0.01\n"), "not both");
}

TEST(Config, TimeStepThatCannotResolveContactOrDampingIsRefused) {
  const Config c = parse_config("[run]\ndt = 0.002\n", "case.toml", {});
  const DerivedNumbers d = derive(c);
  ASSERT_EQ(d.problems.size(), 2u);
  EXPECT_HAS(d.problems[0], "does not resolve the contact time");
  EXPECT_HAS(d.problems[1], "exceeds the lubrication damping time");
  const Config ok = parse_config("[run]\ndt = 0.002\nallow_unresolved_dt = true\n", "case.toml", {});
  EXPECT_TRUE(derive(ok).problems.empty());
}

TEST(Config, InertialOrSoftRegimesAreRefusedUnlessAllowed) {
  const Config c = parse_config("[flow]\nrate = 1.0\n", "case.toml", {});
  const DerivedNumbers d = derive(c);
  ASSERT_EQ(d.problems.size(), 2u);
  EXPECT_HAS(d.problems[0], "Stokes number");
  EXPECT_HAS(d.problems[1], "stiffness-scaled rate");
  EXPECT_TRUE(derive(parse_config("[flow]\nrate = 1.0\n[limits]\nenforce = false\n", "case.toml", {}))
                  .problems.empty());
}

TEST(Config, ResolvedConfigurationRoundTrips) {
  const Config c = parse_config("[system]\nN = 64\nphi = 0.4\n[contacts]\nmu = 0.3\n", "case.toml", {});
  const Config back = parse_config(to_toml(c), "resolved.toml", {});
  EXPECT_EQ(back.system.N, 64);
  EXPECT_EQ(back.system.phi, 0.4);
  EXPECT_EQ(back.contacts.mu, 0.3);
  EXPECT_EQ(back.run.dt, 0.0);
}

TEST(Config, FlowsAndGradients) {
  EXPECT_EQ(parse_config("[flow]\ntype = \"biaxial\"\n", "case.toml", {}).flow.type, "biaxial");
  const Config g = parse_config("[flow]\ntype = \"general\"\ngradient = [[-0.5, 1, 0], [0, 0.5, 0], [0, 0, 0]]\n",
                                "case.toml", {});
  EXPECT_EQ(g.flow.gradient(0, 1), 1.0);
  EXPECT_EQ(g.flow.gradient(1, 1), 0.5);
  EXPECT_HAS(error_of("[flow]\ntype = \"general\"\ngradient = [[1, 0, 0], [0, 0, 0], [0, 0, 0]]\n"),
             "case.toml:3: flow.gradient");
  EXPECT_HAS(error_of("[flow]\ntype = \"general\"\ngradient = [[1, 0, 0], [0, 0, 0], [0, 0, 0]]\n"),
             "traceless");
  EXPECT_EQ(parse_config("[flow]\ntype = \"general\"\ngradient = [[0, 0, 0], [1, 0, 0], [0, 0, 0]]\n",
                         "case.toml", {}).flow.gradient(1, 0), 1.0);
  // Dumps of cells that are not upper-triangular use the general-triclinic form.
  EXPECT_EQ(parse_config("[flow]\ntype = \"general\"\ngradient = [[0, 0, 0], [1, 0, 0], [0, 0, 0]]\n"
                         "[output]\ndump_interval = 0.1\n", "case.toml", {}).output.dump_interval, 0.1);
  EXPECT_HAS(error_of("[flow]\ntype = \"general\"\n"), "needs flow.gradient");
  EXPECT_HAS(error_of("[flow]\ntype = \"planar\"\ngradient = [[0, 1, 0], [0, 0, 0], [0, 0, 0]]\n"),
             "only read for flow.type = \"general\"");
  EXPECT_HAS(error_of("[flow]\ntype = \"elongational\"\n"), "one of \"shear\" \"planar\"");
  EXPECT_HAS(error_of("[system]\nbox = [1, -2, 3]\n"), "three positive relative lengths");
  EXPECT_EQ(parse_config("[system]\nbox = [17.14, 17.14, 1]\n", "case.toml", {}).system.box, "aspect");
}

TEST(Config, OverdampedIntegratorSettingsAndTheirTimeStep) {
  EXPECT_HAS(error_of("[run]\nintegrator = \"brownian\"\n"), "case.toml:2: run.integrator = \"brownian\"");
  EXPECT_HAS(error_of("[run]\npin_threads = \"always\"\n"), "case.toml:2: run.pin_threads = \"always\"");
  EXPECT_EQ(parse_config("[run]\npin_threads = \"no\"\n", "case.toml", {}).run.pin_threads, "no");
  EXPECT_HAS(error_of("[overdamped]\nscheme = \"rk4\"\n"), "overdamped.scheme");
  EXPECT_HAS(error_of("[overdamped]\ntolerance = 0.0\n"), "overdamped.tolerance = 0");
  EXPECT_HAS(error_of("[overdamped]\nsprings = \"stiff\"\n"), "\"implicit\" \"explicit\"");
  EXPECT_HAS(error_of("[overdamped]\nstep = 0.1\n"), "unknown key 'overdamped.step'");
  // Without inertia the automatic step is the configured strain per step (whole steps per
  // output interval); St and the contact time refuse nothing.
  const Config c = parse_config("[run]\nintegrator = \"overdamped\"\n[flow]\nrate = 1.0\n", "case.toml", {});
  const DerivedNumbers d = derive(c);
  EXPECT_TRUE(d.problems.empty());
  EXPECT_DOUBLE_EQ(d.dt, 1e-3);
  EXPECT_EQ(d.steps_per_strain, 1000);
  EXPECT_DOUBLE_EQ(d.viscous_rate, c.fluid.eta_f * c.system.radius * 1.0 / c.contacts.k_n);
  // Explicit springs: the step is a fraction of 6 pi eta_f a / k_n, and a longer one is refused.
  const Config e = parse_config("[run]\nintegrator = \"overdamped\"\n[overdamped]\nsprings = \"explicit\"\n",
                                "case.toml", {});
  const DerivedNumbers de = derive(e);
  EXPECT_TRUE(de.problems.empty());
  EXPECT_LE(de.dt, 1.0 * de.relaxation_time);
  EXPECT_GT(de.dt, 0.9 * de.relaxation_time);
  const Config big = parse_config(
      "[run]\nintegrator = \"overdamped\"\ndt = 0.01\n[overdamped]\nsprings = \"explicit\"\n", "case.toml", {});
  ASSERT_GT(0.01, 5.0 * de.relaxation_time);
  ASSERT_EQ(derive(big).problems.size(), 1u);
  EXPECT_HAS(derive(big).problems[0], "explicit contact springs are unstable");
  const Config back = parse_config(to_toml(e), "resolved.toml", {});
  EXPECT_EQ(back.run.integrator, "overdamped");
  EXPECT_EQ(back.overdamped.springs, "explicit");
}

TEST(Config, ContactDashpotsAndTheTimeScalesTheySet) {
  EXPECT_HAS(error_of("[contacts]\ndashpot_n = -1.0\n"), "contacts.dashpot_n = -1");
  EXPECT_HAS(error_of("[contacts]\ndashpot_t = -0.5\n"), "contacts.dashpot_t");
  const Config plain = parse_config("", "case.toml", {});
  const Config c = parse_config("[contacts]\ndashpot_n = 2.0\ndashpot_t = 0.5\n", "case.toml", {});
  EXPECT_EQ(plain.contacts.dashpot_n, 0.0);
  const Config back = parse_config(to_toml(c), "resolved.toml", {});
  EXPECT_EQ(back.contacts.dashpot_n, 2.0);
  EXPECT_EQ(back.contacts.dashpot_t, 0.5);
  // Velocity-Verlet: the normal dashpot adds to the pair's lubrication damping,
  // m_eff / (eta_f XA11(h_min) + gamma_n); the tangential one damps co-rotation in m / (5 gamma_t).
  const DerivedNumbers d0 = derive(plain), d = derive(c);
  const double m = c.system.density * 4.0 / 3.0 * 3.141592653589793 * std::pow(c.system.radius, 3);
  const double lub = 0.5 * m / d0.damping_time;  // eta_f XA11(h_min)
  EXPECT_NEAR(d.damping_time, std::min(0.5 * m / (lub + 2.0), m / (5.0 * 0.5)), 1e-12 * d.damping_time);
  // The paper's step is set by the contact time; a strong dashpot shortens it.
  const DerivedNumbers strong = derive(parse_config("[contacts]\ndashpot_n = 1000.0\n", "case.toml", {}));
  EXPECT_EQ(d.dt, d0.dt);
  EXPECT_LT(strong.dt, 0.8 * d0.dt);
  EXPECT_NEAR(strong.dt, 0.5 * strong.damping_time, 0.01 * strong.dt);
  // Inertialess with explicit springs: the relaxation time (6 pi eta_f a + 2 gamma_n) / k_n
  // (the stability bound of two spheres pressed apart, tested in test_overdamped) grows.
  const std::string od = "[run]\nintegrator = \"overdamped\"\n[overdamped]\nsprings = \"explicit\"\n";
  const DerivedNumbers e0 = derive(parse_config(od, "case.toml", {}));
  const DerivedNumbers e = derive(parse_config(od + "[contacts]\ndashpot_n = 2.0\n", "case.toml", {}));
  EXPECT_NEAR(e.relaxation_time, e0.relaxation_time + 2.0 * 2.0 / c.contacts.k_n, 1e-12 * e.relaxation_time);
}

TEST(Config, ExactSpringsRefusePressureControlAtTheSpringsLine) {
  const std::string text = "[run]\nintegrator = \"overdamped\"\n[flow]\ncontrol = \"pressure\"\npressure = 0.1\n"
                           "[overdamped]\nsprings = \"exact\"\n";
  const std::string m = error_of(text);
  EXPECT_HAS(m, "case.toml:7");
  EXPECT_HAS(m, "not yet the pressure");
  EXPECT_EQ(error_of("[run]\nintegrator = \"overdamped\"\n[flow]\ncontrol = \"stress\"\nstress = 0.1\n"
                     "[overdamped]\nsprings = \"exact\"\n"),
            "");
}

TEST(Config, AFrictionalSubStepBoundThatNeedsTooManySubStepsIsRefused) {
  // overdamped.friction_strain_step: 1e-3 strain per step in sub-steps of at most 1e-6 would
  // be 1,000 sub-steps; 1e-7 asks for 10,000, more than a step may take. Both solvers are
  // accepted with friction (their sub-steps follow velocity-Verlet: exact_springs_results.md).
  auto config = [](const std::string& mu, const std::string& bound) {
    return parse_config("[run]\nintegrator = \"overdamped\"\n[overdamped]\nsprings = \"exact\"\nsolver = "
                        "\"cholmod\"\n" + (bound.empty() ? "" : "friction_strain_step = " + bound + "\n") +
                            "[contacts]\nmu = " + mu + "\n",
                        "case.toml", {});
  };
  EXPECT_EQ(config("1.0", "").overdamped.friction_strain_step, 6.25e-5);
  EXPECT_TRUE(derive(config("1.0", "")).problems.empty());
  EXPECT_TRUE(derive(config("1.0", "1e-6")).problems.empty());
  EXPECT_TRUE(derive(config("1.0", "0.0")).problems.empty());  // no bound
  const DerivedNumbers d = derive(config("1.0", "1e-7"));
  ASSERT_EQ(d.problems.size(), 1u);
  EXPECT_HAS(d.problems[0], "overdamped.friction_strain_step = 1e-07 with 0.001 strain per step asks for 10000 sub-steps");
  // Without friction the bound does not act, so it is not checked.
  EXPECT_TRUE(derive(config("0.0", "1e-7")).problems.empty());
}

TEST(Config, LinearisedSpringsAreRefusedWhereTheirOverlapErrorExceedsTenLoads) {
  // The paper's k_n, eta_f, a and rate at 1e-3 strain per step: (g dt)^2 / (3 pi eta_f a g /
  // k_n) = 1e-6 / (3 pi 1e-9) = 106.
  const Config c = parse_config("[run]\nintegrator = \"overdamped\"\n", "case.toml", {});
  const DerivedNumbers d = derive(c);
  EXPECT_NEAR(d.linearised_overlap_error, 1e-6 / (3 * kPi * 1e-9), 1e-6);
  ASSERT_EQ(d.problems.size(), 1u);
  EXPECT_HAS(d.problems[0], "overdamped.springs = \"exact\"");
  // Exact springs, or a step below sqrt(3 pi 1e-9 * 10) = 3.1e-4 strain, are accepted.
  EXPECT_TRUE(derive(parse_config("[run]\nintegrator = \"overdamped\"\n[overdamped]\nsprings = \"exact\"\n",
                                  "case.toml", {}))
                  .problems.empty());
  EXPECT_TRUE(derive(parse_config("[run]\nintegrator = \"overdamped\"\n[overdamped]\nstrain_step = 2.5e-4\n",
                                  "case.toml", {}))
                  .problems.empty());
}

TEST(Config, FrictionlessInertialessRunsNearJammingAreToldTheirStepsStressError) {
  // validation/strain_step_results.md: at phi >= 0.575 the default 1e-3 strain per step
  // leaves the stress ~1 % low; 2.5e-4 is within 0.5 %. The run goes ahead, with a note.
  auto config = [](const std::string& phi, const std::string& mu, const std::string& step) {
    return parse_config("[run]\nintegrator = \"overdamped\"\n[overdamped]\nsprings = \"exact\"\n", "case.toml",
                        {"system.phi=" + phi, "contacts.mu=" + mu, "overdamped.strain_step=" + step});
  };
  const DerivedNumbers dense = derive(config("0.60", "0.0", "1e-3"));
  EXPECT_TRUE(dense.problems.empty());
  ASSERT_EQ(dense.notes.size(), 1u);
  EXPECT_HAS(dense.notes[0], "overdamped.strain_step = 0.00025");
  EXPECT_HAS(describe(dense, config("0.60", "0.0", "1e-3")), "note: phi = 0.6 without friction at 0.001 strain per step");
  EXPECT_TRUE(derive(config("0.60", "0.0", "2.5e-4")).notes.empty());
  EXPECT_TRUE(derive(config("0.55", "0.0", "1e-3")).notes.empty());
  // Not where it was not measured: with friction (its sub-steps of 6.25e-5) or with inertia.
  EXPECT_TRUE(derive(config("0.60", "1.0", "1e-3")).notes.empty());
  EXPECT_TRUE(derive(parse_config("", "case.toml", {"system.phi=0.60", "contacts.mu=0.0"})).notes.empty());
}
