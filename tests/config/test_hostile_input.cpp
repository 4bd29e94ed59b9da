// Hostile input: every numeric key of the configuration at non-finite, zero, negative and
// extreme values is refused with a message naming it, or gives derived numbers a run can
// use (finite, positive, a step count that fits); and fuzz loops over the configuration
// parser and the state-file reader, each for a fixed time, in which every input is either
// read or refused with the library's own error, never a crash, a hang or a bare
// exception from deeper down.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <toml++/toml.h>

#include "config/config.hpp"
#include "io/dump.hpp"
#include "config/derived.hpp"
#include "sim/runner.hpp"

using namespace rheodem;
namespace fs = std::filesystem;

namespace {
// The time each fuzz loop runs.
constexpr double kFuzzSeconds = 2.0;

// Every section.key = number of the resolved default configuration.
std::vector<std::pair<std::string, bool>> numeric_keys() {
  const toml::table t = toml::parse(to_toml(parse_config("", "case.toml", {})));
  std::vector<std::pair<std::string, bool>> keys;
  for (const auto& [section, node] : t) {
    const toml::table* s = node.as_table();
    if (!s) continue;
    for (const auto& [key, value] : *s)
      if (value.is_number())
        keys.push_back({std::string(section.str()) + "." + std::string(key.str()), value.is_integer()});
  }
  return keys;
}

// The text with 1 to `max_edits` random edits: a character inserted, a run of up to
// `max_cut` deleted, one replaced, or a piece of up to `max_copy` duplicated elsewhere.
std::string mutate(std::string text, const std::string& alphabet, std::mt19937_64& rng, int max_edits,
                   std::size_t max_cut, std::size_t max_copy) {
  const int edits = 1 + int(rng() % max_edits);
  for (int e = 0; e < edits && !text.empty(); ++e) {
    const std::size_t at = rng() % text.size();
    switch (rng() % 4) {
      case 0: text.insert(at, 1, alphabet[rng() % alphabet.size()]); break;
      case 1: text.erase(at, 1 + rng() % max_cut); break;
      case 2: text[at] = alphabet[rng() % alphabet.size()]; break;
      default: text.insert(at, text.substr(rng() % text.size(), rng() % max_copy)); break;
    }
  }
  return text;
}

// A usable run: a positive finite step, a step count per strain that fits, finite time scales.
void expect_usable(const DerivedNumbers& d, const std::string& what) {
  EXPECT_TRUE(std::isfinite(d.dt) && d.dt > 0.0) << what << ": dt = " << d.dt;
  EXPECT_GE(d.steps_per_strain, 1) << what;
  EXPECT_LT(double(d.steps_per_strain), kMaxSteps) << what;
}
}  // namespace

TEST(HostileInput, EveryNumericKeyAtEveryExtremeIsRefusedByNameOrUsable) {
  const auto keys = numeric_keys();
  ASSERT_GT(keys.size(), 30u);  // the whole table, not a handful
  const std::vector<std::string> floats = {"nan", "inf", "-inf", "0.0", "-1.0", "1e-300", "1e300", "-1e300",
                                           "4.9e-324"};
  const std::vector<std::string> ints = {"0", "-1", "2147483648", "9223372036854775807", "-9223372036854775808"};
  int refused = 0, usable = 0;
  for (const auto& [key, integer] : keys) {
    for (const std::string& v : integer ? ints : floats) {
      const std::string what = key + " = " + v;
      Config c;
      try {
        c = parse_config("", "case.toml", {key + "=" + v});
      } catch (const ConfigError& e) {
        // Refused while reading: the message names the key.
        EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << what << ": " << e.what();
        ++refused;
        continue;
      }
      try {
        expect_usable(validate_run(c, false), what);
        ++usable;
      } catch (const ConfigError& e) {
        ++refused;  // refused by the derived numbers (what `check` and `run` both refuse)
      } catch (const std::exception& e) {
        ADD_FAILURE() << what << ": " << e.what() << " (not a ConfigError)";
      }
    }
  }
  std::printf("%zu numeric keys: %d extreme values refused, %d usable\n", keys.size(), refused, usable);
  EXPECT_GT(refused, usable);  // most extremes are refused ...
  EXPECT_GT(usable, 0);        // ... but not everything (0 is a fine seed, mu or dashpot)
}

TEST(HostileInput, ConfigParserFuzz) {
  const std::string seed_text =
      "[system]\nN = 500\nphi = 0.50\nseed = 1\nbox = \"cube\"\n[contacts]\nmu = 1.0\n[flow]\n"
      "rate = 0.02\n[run]\nwindow = [1.0, 2.0]\nend_at_box_limit = true\n"
      "[output]\ninterval = 0.01\n[[protocol]]\nflow = \"shear\"\nstrain = 0.5\n[[protocol]]\n"
      "flow = \"shear\"\namplitude = 0.1\nfrequency = 0.1\ncycles = 1\n";
  validate_run(parse_config(seed_text, "fuzz.toml", {}), false);  // the unmutated text is valid
  const std::string alphabet = "[]=.\"'#\n0123456789eE+-, abcdefghijklmnopqrstuvwxyz_{}\\";
  std::mt19937_64 rng(20261219);
  const auto start = std::chrono::steady_clock::now();
  long cases = 0, read = 0;
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < kFuzzSeconds) {
    const std::string text = mutate(seed_text, alphabet, rng, 6, 8, 40);
    ++cases;
    try {
      const Config c = parse_config(text, "fuzz.toml", {});
      validate_run(c, false);
      ++read;
    } catch (const ConfigError&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << "input:\n" << text << "\nthrew " << e.what() << " (not a ConfigError)";
      break;
    }
  }
  std::printf("config fuzz: %ld inputs in %.0f s, %ld of them valid\n", cases, kFuzzSeconds, read);
  EXPECT_GT(cases, 1000);
  EXPECT_GT(read, 0);  // some mutations stay valid: the loop reaches past the parser
}

TEST(HostileInput, StateFileReaderFuzz) {
  const fs::path dir = fs::temp_directory_path() / "rheodem_test_dump_fuzz";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const Config c = parse_config("[system]\nN = 20\nphi = 0.3\n", "case.toml", {});
  const std::string good = dump_frame(0, make_initial_state(c, 0).box, make_initial_state(c, 0).particles, 17);
  const std::string path = (dir / "state.lammpstrj").string();
  const std::string alphabet = "0123456789.-e+ \nITEM:naif";
  std::mt19937_64 rng(7);
  const auto start = std::chrono::steady_clock::now();
  long cases = 0, read = 0;
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < kFuzzSeconds) {
    const std::string text = mutate(good, alphabet, rng, 4, 20, 200);
    { std::ofstream(path, std::ios::trunc) << text; }
    ++cases;
    try {
      const DumpFrame f = read_dump(path, 1.0);
      EXPECT_TRUE(consistent(f.particles));
      for (std::size_t i = 0; i < f.particles.size(); ++i) {
        ASSERT_TRUE(std::isfinite(f.particles.position[i].x) && f.particles.radius[i] > 0.0);
      }
      ++read;
    } catch (const std::runtime_error& e) {
      // Refusals name the file.
      if (std::string(e.what()).find(path) == std::string::npos) {
        ADD_FAILURE() << "a refusal that does not name the file: " << e.what();
        break;
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << "input:\n" << text.substr(0, 400) << "\nthrew " << e.what() << " (not a located error)";
      break;
    }
  }
  std::printf("state-file fuzz: %ld inputs in %.0f s, %ld of them read\n", cases, kFuzzSeconds, read);
  EXPECT_GT(cases, 500);
  EXPECT_GT(read, 0);
  // The header's atom count is bounded by the file before anything is allocated.
  { std::ofstream(path, std::ios::trunc) << "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2000000000\n"; }
  try {
    read_dump(path, 1.0);
    ADD_FAILURE() << "a header claiming 2e9 atoms was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("atoms claimed"), std::string::npos) << e.what();
  }
  // A device, a directory, and a trajectory with two frames.
  EXPECT_THROW(read_dump("/dev/zero", 1.0), std::runtime_error);
  EXPECT_THROW(read_dump(dir.string(), 1.0), std::runtime_error);
  { std::ofstream(path, std::ios::trunc) << good << good; }
  try {
    read_dump(path, 1.0);
    ADD_FAILURE() << "a two-frame dump was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("a second frame"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
