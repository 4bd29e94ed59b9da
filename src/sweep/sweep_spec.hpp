// A sweep: a grid of configuration values expanded into runs.
//
//   base = "base.toml"        # optional: every run starts from it (relative to this file)
//   output = "sweep"          # root of the run directories (relative to this file)
//   workers = 2               # runs at once on this machine
//   threads_per_run = 1
//   chain_biaxial = true      # biaxial runs start from the matching uniaxial final state
//   [fixed]                   # overrides applied to every run
//   "run.strain" = 3.0
//   [grid]                    # one axis per key: a list, or an inclusive range
//   "system.phi" = [0.50, 0.55]
//   "flow.type" = ["shear", "uniaxial", "biaxial"]
//   "contacts.mu" = {from = 0.0, to = 1.0, step = 0.5}
//   "system.seed" = {from = 1, to = 3}
//
// Or, instead of [grid], parts: grids of their own, each with its own overrides, whose
// runs follow one another (all the first part's, then the second's). Every part lists
// the same grid keys, so that the results table has one column per key:
//   [[part]]
//   fixed = {"run.integrator" = "overdamped"}
//   grid = {"contacts.mu" = [0.0], "system.phi" = [0.58, 0.62]}
//   [[part]]
//   fixed = {"run.integrator" = "verlet"}
//   grid = {"contacts.mu" = [1.0], "system.phi" = [0.53, 0.56]}
//
// Runs are the Cartesian product of the axes, in the order the axes appear in the file
// (the first axis varies slowest). A run's directory name joins one readable token per
// axis (phi0.5_shear_mu1_seed2): stable for a given file, so a sweep run again finds
// its finished runs.
#pragma once

#include <string>
#include <vector>

namespace rheodem {

struct SweepAxis {
  std::string key;                  // section.key of the run configuration
  std::vector<std::string> values;  // TOML literals ("0.5", "\"shear\"", "true")
  std::vector<std::string> tokens;  // their name tokens ("phi0.5", "shear")
};

struct SweepRun {
  int index = 0;                        // position in the expansion
  std::string name;                     // directory name
  std::vector<std::string> overrides;   // fixed, then grid values, as key=value
  std::vector<std::pair<std::string, std::string>> point;  // grid key -> TOML literal
  std::string flow;                     // the run's flow.type, if the grid sets it
  int depends_on = -1;                  // index of the run whose final state it starts from
  int group = 0;                        // runs of one chain share a group (same MPI rank)
  int part = 0;                         // the [[part]] it comes from (0 without parts)
};

// One grid: its own overrides (after the sweep's [fixed]) and axes.
struct SweepPart {
  std::vector<std::string> fixed;  // key=value overrides
  std::vector<SweepAxis> axes;
};

struct SweepSpec {
  std::string source;      // the sweep file
  std::string base;        // base configuration path (resolved), may be empty
  std::string output;      // output root (resolved)
  int workers = 1;
  int threads_per_run = 1;
  bool chain_biaxial = false;
  std::vector<std::string> fixed;  // key=value overrides
  std::vector<SweepAxis> axes;     // [grid]; with parts, the first part's (every part has their keys)
  std::vector<SweepPart> parts;    // [[part]] (empty: the one grid above)
};

// Reads a sweep file; throws ConfigError naming the file, line, key and what was expected.
SweepSpec load_sweep(const std::string& path);

// The runs of a sweep (with chain dependencies when chain_biaxial is set).
std::vector<SweepRun> expand_sweep(const SweepSpec& spec);

// Name token of one axis value: numbers prefixed by the key's last component
// (system.phi = 0.5 -> "phi0.5"), strings as they are (flow.type = "shear" -> "shear"),
// characters outside [A-Za-z0-9._-] replaced by '-'.
std::string axis_token(const std::string& key, const std::string& literal);

}  // namespace rheodem
