// Sweep files: expansion of the grid, run names, chains and located errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "config/config.hpp"
#include "config/derived.hpp"
#include "sweep/sweep_runner.hpp"
#include "sweep/sweep_spec.hpp"

using namespace rheodem;

namespace {
std::string write_file(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "rheodem_test_sweep";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

std::string first_error(const std::string& path) {
  try {
    load_sweep(path);
  } catch (const ConfigError& e) {
    return e.messages().front();
  }
  return "";
}
}  // namespace

TEST(Sweep, ExpandsTheGridInFileOrderWithReadableStableNames) {
  const std::string path = write_file("grid.toml", R"(output = "out"
workers = 3
[fixed]
"run.strain" = 0.5
"run.window" = [0.25, 0.5]
[grid]
"system.phi" = [0.5, 0.55]
"flow.type" = ["shear", "uniaxial"]
"contacts.mu" = {from = 0.0, to = 1.0, step = 0.5}
"system.seed" = {from = 1, to = 2}
)");
  const SweepSpec s = load_sweep(path);
  EXPECT_EQ(s.workers, 3);
  ASSERT_EQ(s.axes.size(), 4u);
  EXPECT_EQ(s.axes[0].key, "system.phi");  // file order, not alphabetical
  EXPECT_EQ(s.axes[2].values, (std::vector<std::string>{"0.0", "0.5", "1.0"}));
  const std::vector<SweepRun> runs = expand_sweep(s);
  ASSERT_EQ(runs.size(), 2u * 2u * 3u * 2u);
  EXPECT_EQ(runs[0].name, "phi0.5_shear_mu0_seed1");
  EXPECT_EQ(runs[1].name, "phi0.5_shear_mu0_seed2");   // the last axis varies fastest
  EXPECT_EQ(runs.back().name, "phi0.55_uniaxial_mu1_seed2");
  EXPECT_EQ(runs[1].overrides.front(), "run.strain=0.5");
  EXPECT_EQ(runs[1].overrides[1], "run.window=[0.25, 0.5]");
  // ... which the configuration reads as the array it is.
  EXPECT_EQ(parse_config("", "base.toml", {runs[1].overrides[1]}).run.window_start, 0.25);
  EXPECT_EQ(runs[1].overrides.back(), "system.seed=2");
  EXPECT_EQ(runs[7].flow, "uniaxial");
  // The same file expands to the same names (a rerun finds its runs).
  const std::vector<SweepRun> again = expand_sweep(load_sweep(path));
  for (std::size_t k = 0; k < runs.size(); ++k) EXPECT_EQ(again[k].name, runs[k].name);
}

TEST(Sweep, BiaxialRunsChainToTheMatchingUniaxialRun) {
  const std::string path = write_file("chain.toml", R"(output = "out"
chain_biaxial = true
[grid]
"flow.type" = ["uniaxial", "biaxial", "shear"]
"system.seed" = [1, 2]
)");
  const std::vector<SweepRun> runs = expand_sweep(load_sweep(path));
  ASSERT_EQ(runs.size(), 6u);
  EXPECT_EQ(runs[2].name, "biaxial_seed1");
  EXPECT_EQ(runs[2].depends_on, 0);  // uniaxial_seed1
  EXPECT_EQ(runs[3].depends_on, 1);
  EXPECT_EQ(runs[2].group, runs[0].group);
  EXPECT_EQ(runs[0].depends_on, -1);
  EXPECT_EQ(runs[4].depends_on, -1);
}

TEST(Sweep, TokensAreShortAndSafe) {
  EXPECT_EQ(axis_token("system.phi", "0.55000000000000004"), "phi0.55");
  EXPECT_EQ(axis_token("contacts.mu", "1.0"), "mu1");
  EXPECT_EQ(axis_token("flow.type", "\"planar\""), "planar");
  EXPECT_EQ(axis_token("system.initial_state", "\"a/b c.dump\""), "a-b-c.dump");
  EXPECT_EQ(axis_token("contacts.k_n", "50000.0"), "k_n50000");
}

TEST(Sweep, ErrorsNameTheFileLineAndKey) {
  EXPECT_NE(first_error(write_file("e1.toml", "output = \"o\"\n[grid]\n\"system.phi\" = {from = 0.5}\n"))
                .find("e1.toml:3: grid.system.phi: a range needs"),
            std::string::npos);
  EXPECT_NE(first_error(write_file("e2.toml", "output = \"o\"\nworkerz = 2\n[grid]\n\"system.seed\" = [1]\n"))
                .find("e2.toml:2: unknown key 'workerz'"),
            std::string::npos);
  // A typo in a configuration key is caught before any run starts.
  EXPECT_NE(first_error(write_file("e3.toml", "output = \"o\"\n[grid]\n\"system.phii\" = [0.5]\n"))
                .find("phii"),
            std::string::npos);
  EXPECT_NE(first_error(write_file("e4.toml", "output = \"o\"\n[grid]\n\"system.seed\" = [1, 1]\n"))
                .find("listed twice"),
            std::string::npos);
  EXPECT_NE(first_error(write_file("e5.toml", "[grid]\n\"system.seed\" = [1]\n")).find("output"),
            std::string::npos);
}

TEST(Sweep, ARunIsFinishedWhenItCompletedTheStrainItWasAskedFor) {
  auto summary = [](const char* stop, double reached, double planned) {
    nlohmann::json s;
    s["run"]["stop"] = stop;
    s["run"]["final_strain"] = reached;
    s["parameters"]["strain"] = planned;
    return s;
  };
  // A protocol's whole-step segments end a fraction of a step short of the nominal total.
  EXPECT_TRUE(summary_finished(summary("completed", 0.24424, 0.2442478), 0.2442478));
  // Asked for more (run.strain raised): resume.
  EXPECT_FALSE(summary_finished(summary("completed", 0.24424, 0.2442478), 0.5));
  EXPECT_FALSE(summary_finished(summary("interrupted", 0.1, 0.2442478), 0.2442478));
  EXPECT_TRUE(summary_finished(summary("ended at the box limit: ...", 2.9, 4.5), 4.5));
}

TEST(Sweep, PartsAreGridsOfTheirOwnRunOneAfterTheOther) {
  // Two frictions with their own integrator and volume fractions: every run gets the
  // sweep's [fixed], then its part's fixed, then its grid values; the first part's runs
  // come first; biaxial chains stay within their part.
  const std::string path = write_file("parts.toml", R"(output = "out"
chain_biaxial = true
[fixed]
"run.strain" = 0.5
[[part]]
fixed = {"run.integrator" = "overdamped"}
grid = {"contacts.mu" = [0.0], "system.phi" = [0.5, 0.625], "flow.type" = ["uniaxial", "biaxial"]}
[[part]]
fixed = {"run.integrator" = "verlet"}
[part.grid]
"contacts.mu" = [1.0]
"system.phi" = [0.5]
"flow.type" = ["uniaxial", "biaxial"]
)");
  const SweepSpec s = load_sweep(path);
  ASSERT_EQ(s.parts.size(), 2u);
  ASSERT_EQ(s.axes.size(), 3u);  // the first part's keys: the results table's columns
  const std::vector<SweepRun> runs = expand_sweep(s);
  ASSERT_EQ(runs.size(), 4u + 2u);
  EXPECT_EQ(runs[0].name, "mu0_phi0.5_uniaxial");  // file order within an inline table too
  EXPECT_EQ(runs[3].name, "mu0_phi0.625_biaxial");
  EXPECT_EQ(runs[4].name, "mu1_phi0.5_uniaxial");
  EXPECT_EQ(runs[4].index, 4);
  EXPECT_EQ(runs[4].part, 1);
  EXPECT_EQ(runs[0].overrides,
            (std::vector<std::string>{"run.strain=0.5", "run.integrator=\"overdamped\"", "contacts.mu=0.0",
                                      "system.phi=0.5", "flow.type=\"uniaxial\""}));
  EXPECT_EQ(runs[5].overrides[1], "run.integrator=\"verlet\"");
  EXPECT_EQ(runs[1].depends_on, 0);
  EXPECT_EQ(runs[3].depends_on, 2);
  EXPECT_EQ(runs[5].depends_on, 4);

  // Parts must share their keys, and a sweep has a [grid] or parts, not both.
  EXPECT_NE(first_error(write_file("p1.toml", R"(output = "o"
[[part]]
grid = {"system.phi" = [0.5]}
[[part]]
grid = {"system.seed" = [1]}
)")).find("part 2: every part must list the same grid keys"),
            std::string::npos);
  EXPECT_NE(first_error(write_file("p2.toml", R"(output = "o"
[grid]
"system.seed" = [1]
[[part]]
grid = {"system.phi" = [0.5]}
)")).find("not both"),
            std::string::npos);
  EXPECT_NE(first_error(write_file("p3.toml", R"(output = "o"
[[part]]
grid = {"system.phi" = [0.5]}
fixd = {"run.strain" = 1.0}
)")).find("p3.toml:4: part 1: unknown key 'fixd'"),
            std::string::npos);
  // A typo in a later part's key is caught before any run starts.
  EXPECT_NE(first_error(write_file("p4.toml", R"(output = "o"
[[part]]
grid = {"system.phi" = [0.5]}
[[part]]
fixed = {"run.integratr" = "verlet"}
grid = {"system.phi" = [0.55]}
)")).find("integratr"),
            std::string::npos);
}

TEST(Sweep, AChainedRunIsRecognisedFromAnotherCheckout) {
  // The signature of a biaxial run started from /a/runs/u/checkpoint.bin matches the same
  // run from /b/elsewhere/runs/u/checkpoint.bin, but not one started from another run.
  const std::string head = "N=100 phi=0x1p-1 seed=1 state=", tail = " eta_f=0x1.999999999999ap-4 flow=biaxial";
  EXPECT_EQ(portable_signature(head + "/a/runs/u/checkpoint.bin" + tail),
            portable_signature(head + "/b/elsewhere/runs/u/checkpoint.bin" + tail));
  EXPECT_NE(portable_signature(head + "/a/runs/u/checkpoint.bin" + tail),
            portable_signature(head + "/a/runs/v/checkpoint.bin" + tail));
  EXPECT_NE(portable_signature(head + tail), portable_signature(head + "/a/runs/u/checkpoint.bin" + tail));
  EXPECT_EQ(portable_signature(head + tail), head + tail);
}

TEST(Sweep, EveryPresetLoadsAndItsRunsAreConfigurationsThatLoad) {
  // The presets' sweep files (presets/*/sweep.toml and the paper preset's size check): each
  // parses, and every run's configuration loads (load_sweep checks each part's first and
  // last run; here all of them), so a preset cannot fail on a typo hours into its sweep.
  // The paper preset is the paper's parameters: N = 3000, strain 4.5 with the window
  // 1-4.5, the inertialess integrator at its default step without friction below the
  // volume fraction where `rheodem check` asks for a shorter step (config/derived.hpp), and
  // velocity-Verlet elsewhere (at t_c/16, validation/verlet_dt_results.md, in the size check
  // too), and extension in the generalised Kraynik-Reinelt cell.
  const std::string root = RHEODEM_SOURCE_DIR;
  for (const std::string name : {"quick/sweep.toml", "reproduce/sweep.toml", "paper/sweep.toml", "paper/size_check.toml"}) {
    const SweepSpec s = load_sweep(root + "/presets/" + name);
    const std::vector<SweepRun> runs = expand_sweep(s);
    ASSERT_FALSE(runs.empty()) << name;
    for (const SweepRun& r : runs) {
      const Config c = load_config(s.base, r.overrides);
      if (name.rfind("paper/", 0) == 0) {
        // (validation/strain_step_results.md: the inertialess default step is within 0.3 %
        // of velocity-Verlet below that volume fraction, and costs more than it above.)
        const bool inertialess = c.contacts.mu == 0.0 && c.system.phi < kDenseStrainStepPhi;
        EXPECT_EQ(c.run.integrator, inertialess ? "overdamped" : "verlet") << name << " " << r.name;
        if (inertialess) {
          EXPECT_EQ(c.overdamped.strain_step, Config{}.overdamped.strain_step) << name << " " << r.name;
        } else {
          EXPECT_EQ(c.run.contact_steps, 16.0) << name << " " << r.name;
        }
      }
      if (name != "paper/sweep.toml") continue;
      EXPECT_EQ(c.system.N, 3000) << r.name;
      EXPECT_EQ(c.run.strain, 4.5) << r.name;
      EXPECT_EQ(c.run.window_start, 1.0) << r.name;
      EXPECT_EQ(c.flow.boundaries, c.flow.type == "shear" ? "auto" : "generalised-kraynik-reinelt") << r.name;
    }
  }
  EXPECT_EQ(expand_sweep(load_sweep(root + "/presets/paper/sweep.toml")).size(), 168u);
}
