// Whole runs through the runner: checkpoint/resume is bit-identical to an
// uninterrupted run (time series and state, across a change of thread count), the
// summary averages the window, and a state written by `init` starts a run.
#include <gtest/gtest.h>
#include <omp.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/checkpoint.hpp"
#include "config/config.hpp"
#include "io/dump.hpp"
#include "sim/runner.hpp"
#include "resume_support.hpp"
#include "test_support.hpp"

using namespace rheodem;
using rheodem::fixtures::read_text;
namespace fs = std::filesystem;

namespace {

// A small, quick, contact-rich system (reduced cost: soft particles, higher rate).
Config small_config(const fs::path& dir, double strain) {
  return parse_config("[system]\nN = 200\nphi = 0.56\nseed = 3\n"
                      "[contacts]\nk_n = 2000.0\n"
                      "[flow]\nrate = 0.05\n"
                      "[limits]\nenforce = false\n"
                      "[run]\nwindow = [0.01, 0.02]\n"
                      "[output]\ninterval = 0.002\ncheckpoint_interval = 0.005\ndump_interval = 0.01\n",
                      "test.toml",
                      {"output.dir=\"" + dir.string() + "\"", "run.strain=" + std::to_string(strain)});
}
}  // namespace

TEST(Runner, ResumeIsBitIdenticalToAnUninterruptedRun) {
  const fs::path base = fs::temp_directory_path() / "rheodem_test_resume";
  fs::remove_all(base);
  ASSERT_TRUE(rheodem::fixtures::run_full_and_resumed(base, small_config, 0.011, 0.02, {2, 1, 2}));

  const std::string full = read_text(base / "full" / "timeseries.csv");
  EXPECT_GT(std::count(full.begin(), full.end(), '\n'), 8);
  EXPECT_EQ(full, read_text(base / "split" / "timeseries.csv"));
  EXPECT_EQ(read_text(base / "full" / "trajectory.lammpstrj"), read_text(base / "split" / "trajectory.lammpstrj"));
  // The resumed run's summary keeps both sessions, whose steps join up to the final step;
  // its totals are over both.
  const nlohmann::json split = nlohmann::json::parse(read_text(base / "split" / "summary.json"));
  const auto& sessions = split["run"]["sessions"];
  ASSERT_EQ(sessions.size(), 2u);
  EXPECT_EQ(sessions[0]["first_step"].get<long>(), 0);
  EXPECT_EQ(sessions[0]["stop"].get<std::string>(), "completed");
  EXPECT_EQ(sessions[1]["first_step"].get<long>(), sessions[0]["last_step"].get<long>());
  EXPECT_EQ(sessions[1]["last_step"].get<long>(), split["run"]["final_step"].get<long>());
  EXPECT_EQ(split["run"]["steps"].get<long>(), split["run"]["final_step"].get<long>());
  EXPECT_DOUBLE_EQ(split["run"]["wall_seconds"].get<double>(),
                   sessions[0]["wall_seconds"].get<double>() + sessions[1]["wall_seconds"].get<double>());
  EXPECT_EQ(split["run"]["initial_state"].get<std::string>(), "packing");
  const Config c = small_config(base / "full", 0.02);
  const DerivedNumbers d = derive(c);
  const std::string sig = trajectory_signature(c, d.dt);
  const SimulationSnapshot a = read_checkpoint((base / "full" / "checkpoint.bin").string(), sig);
  const SimulationSnapshot b = read_checkpoint((base / "split" / "checkpoint.bin").string(), sig);
  ASSERT_EQ(a.step, b.step);
  ASSERT_GT(a.contacts.size(), 0u);
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  for (std::size_t k = 0; k < a.contacts.size(); ++k) {
    EXPECT_EQ(a.contacts[k].spring.x, b.contacts[k].spring.x);
    EXPECT_EQ(a.contacts[k].spring.y, b.contacts[k].spring.y);
  }
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    ASSERT_EQ(a.particles.position[i].x, b.particles.position[i].x);
    ASSERT_EQ(a.particles.velocity[i].z, b.particles.velocity[i].z);
    ASSERT_EQ(a.particles.angular_velocity[i].y, b.particles.angular_velocity[i].y);
  }

  // The summary averages exactly the rows inside the window.
  const auto j = nlohmann::json::parse(read_text(base / "full" / "summary.json"));
  EXPECT_TRUE(j["steady"]["window_complete"].get<bool>());
  EXPECT_EQ(j["steady"]["rows"].get<long>(), 6);  // strains 0.010, 0.012, ..., 0.020
  EXPECT_EQ(j["run"]["stop"], "completed");

  // Resuming with different physics is refused.
  Config other = small_config(base / "split", 0.03);
  other.contacts.mu = 0.5;
  RunOptions resume;
  resume.verbosity = 0;
  resume.resume = true;
  EXPECT_THROW(run(other, resume), std::runtime_error);
  fs::remove_all(base);
}

TEST(Runner, AnInitialStateFileStartsARunAndMustMatchTheConfiguration) {
  const fs::path base = fs::temp_directory_path() / "rheodem_test_init";
  fs::remove_all(base);
  Config c = small_config(base / "run", 0.004);
  const InitialState s = make_initial_state(c, 0);
  const std::string state = (base / "state.lammpstrj").string();
  write_initial_state(state, s);
  const DumpFrame f = read_dump(state, 1.0);
  ASSERT_EQ(f.particles.size(), s.particles.size());
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    EXPECT_EQ(f.particles.position[i].x, s.particles.position[i].x);
    EXPECT_EQ(f.particles.radius[i], s.particles.radius[i]);
  }
  c.system.initial_state = state;
  RunOptions quiet;
  quiet.verbosity = 0;
  EXPECT_EQ(run(c, quiet), kExitOk);
  c.system.phi = 0.5;
  EXPECT_THROW(run(c, quiet), ConfigError);
  quiet.overwrite = true;  // the state is refused before the directory is looked at
  EXPECT_THROW(run(c, quiet), ConfigError);
  // Another run's checkpoint as the initial state is checked the same way: its N, phi,
  // smaller radius and radius ratio must be the configuration's.
  Config from_checkpoint = small_config(base / "next", 0.004);
  from_checkpoint.system.initial_state = (base / "run" / "checkpoint.bin").string();
  EXPECT_NO_THROW(check_initial_state(from_checkpoint));
  for (const char* wrong : {"system.phi=0.5", "system.radius_ratio=1.2", "system.radius=0.4"}) {
    Config w = parse_config(to_toml(from_checkpoint), "next.toml", {wrong});
    try {
      check_initial_state(w);
      ADD_FAILURE() << wrong << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("differs from system."), std::string::npos) << e.what();
    }
  }
  fs::remove_all(base);
}

TEST(Runner, AnExtensionalRunThatWouldCollapseTheCellIsRefusedOrEndedThere) {
  const fs::path base = fs::temp_directory_path() / "rheodem_test_collapse";
  fs::remove_all(base);
  Config c = small_config(base / "uni", 3.0);
  c.flow.type = "uniaxial";
  c.system.box = "cube";
  c.system.phi = 0.4;  // dilute enough that the thinning cell does not jam these soft spheres
  RunOptions quiet;
  quiet.verbosity = 0;
  try {
    run(c, quiet);
    FAIL() << "a cube of 200 spheres cannot take a uniaxial strain of 3";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("before run.strain = 3"), std::string::npos) << e.what();
  }
  c.run.end_at_box_limit = true;
  c.run.strain = 2.5;  // the cube's x and y widths reach 2 list ranges near strain 1.9
  c.output.dump_interval = 0.0;
  ASSERT_EQ(run(c, quiet), kExitOk);
  const auto j = nlohmann::json::parse(read_text(base / "uni" / "summary.json"));
  EXPECT_NE(j["run"]["stop"].get<std::string>().find("ended at the box limit"), std::string::npos);
  const double limit = j["run"]["box_limit_strain"].get<double>();
  EXPECT_GT(limit, 0.0);
  EXPECT_LT(limit, 2.5);
  EXPECT_LE(j["run"]["final_strain"].get<double>(), limit);
  fs::remove_all(base);
}

TEST(Runner, AnExactSpringsStressControlledRunResumesBitIdenticallyAndReportsItsNewtonSolves) {
  // The paper's stiffness and eta_f, frictionless, sigma_xy held at 0.01: each step's rate
  // comes from secant iterations that start afresh every step, so a resumed run takes the
  // same iterates as an uninterrupted one.
  auto config = [](const fs::path& dir, double strain) {
    return parse_config("[system]\nN = 100\nphi = 0.50\nseed = 3\n"
                        "[contacts]\nmu = 0.0\n"
                        "[flow]\ncontrol = \"stress\"\nstress = 0.01\n"
                        "[run]\nintegrator = \"overdamped\"\nwindow = [0.01, 0.02]\n"
                        "[overdamped]\nsprings = \"exact\"\n"
                        "[output]\ninterval = 0.002\ncheckpoint_interval = 0.005\ndump_interval = 0\n",
                        "test.toml",
                        {"output.dir=\"" + dir.string() + "\"", "run.strain=" + std::to_string(strain)});
  };
  const fs::path base = fs::temp_directory_path() / "rheodem_test_exact_resume";
  fs::remove_all(base);
  ASSERT_TRUE(rheodem::fixtures::run_full_and_resumed(base, config, 0.011, 0.02));
  const std::string full = read_text(base / "full" / "timeseries.csv");
  EXPECT_GT(std::count(full.begin(), full.end(), '\n'), 8);
  EXPECT_EQ(full, read_text(base / "split" / "timeseries.csv"));
  const nlohmann::json s = nlohmann::json::parse(read_text(base / "full" / "summary.json"));
  const auto& fb = s["run"]["force_balance"];
  EXPECT_GE(fb["newton_solves_per_step_mean"].get<double>(), 1.0);
  EXPECT_GE(fb["newton_solves_per_step_max"].get<int>(), 1);
  fs::remove_all(base);
}
