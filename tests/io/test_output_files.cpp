// The files a run writes and reads back: atomic replacement (also through links and
// into devices), checked writes, checkpoints that refuse damage, time series that
// survive a torn row but not a lost one, the directory lock, and TOML literals that carry
// any string as data.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/checkpoint.hpp"
#include "config/config.hpp"
#include "io/output_file.hpp"
#include "io/run_directory.hpp"
#include "io/timeseries.hpp"
#include "sweep/sweep_spec.hpp"
#include "test_support.hpp"

using namespace rheodem;
namespace fs = std::filesystem;

namespace {
fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A snapshot of three particles with one contact, every field set.
SimulationSnapshot small_snapshot() {
  SimulationSnapshot s;
  s.step = 1234;
  s.lattice = 3.0 * Mat3::identity();
  s.initial_lattice = s.lattice;
  s.reference_lattice = s.lattice;
  for (int i = 0; i < 3; ++i) {
    s.particles.position.push_back({0.5 * i, 0.25, 1.0 + i});
    s.particles.velocity.push_back({0.0, 0.01 * i, 0.0});
    s.particles.angular_velocity.push_back({0.0, 0.0, 0.1});
    s.particles.force.push_back({});
    s.particles.torque.push_back({});
    s.particles.radius.push_back(i == 0 ? 0.7 : 0.5);
    s.particles.mass.push_back(1.0);
    s.particles.inertia.push_back(0.1);
    s.particles.type.push_back(i == 0 ? 2 : 1);
    s.particles.id.push_back(i);
    s.reference_positions.push_back(s.particles.position.back());
  }
  s.contacts.push_back({0, 1, {1e-4, 0.0, 0.0}, 1, 0, {}});
  return s;
}
}  // namespace

TEST(OutputFiles, ReplaceIsAtomicFollowsLinksAndWritesIntoDevices) {
  const fs::path d = fresh("rheodem_test_replace");
  replace_file((d / "a.txt").string(), "first\n");
  replace_file((d / "a.txt").string(), "second\n");
  EXPECT_EQ(slurp(d / "a.txt"), "second\n");
  for (const auto& entry : fs::directory_iterator(d))  // no temporary left behind
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  // Through a link the linked file is replaced and the link stays a link.
  fs::create_symlink(d / "a.txt", d / "link.txt");
  replace_file((d / "link.txt").string(), "third\n");
  EXPECT_TRUE(fs::is_symlink(d / "link.txt"));
  EXPECT_EQ(slurp(d / "a.txt"), "third\n");
  // A full device: the failure names the file and the reason, and the device stays one.
  try {
    replace_file("/dev/full", "x");
    FAIL() << "a write to /dev/full succeeded";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full: cannot write: No space left on device"), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
  // An append-only file reports its failure too.
  AppendFile full("/dev/full", false);
  EXPECT_THROW(full.write("row\n"), OutputError);
  fs::remove_all(d);
}

TEST(OutputFiles, CheckpointRoundTripsAndRefusesEveryFlippedByte) {
  const fs::path d = fresh("rheodem_test_checkpoint_crc");
  const std::string path = (d / "c.bin").string();
  write_checkpoint(path, small_snapshot(), "sig", 17);
  long rows = -1;
  const SimulationSnapshot back = read_checkpoint(path, "sig", &rows);
  EXPECT_EQ(rows, 17);
  EXPECT_EQ(back.step, 1234);
  EXPECT_EQ(back.particles.position[2].z, 3.0);
  EXPECT_EQ(back.contacts[0].spring.x, 1e-4);
  const std::string good = slurp(path);
  // Every byte after the magic and version, flipped by one bit at a time in turn: not one
  // damaged file is read (the CRC, or a size check before it, refuses each).
  int refused = 0;
  for (std::size_t k = 12; k < good.size(); ++k) {
    std::string bad = good;
    bad[k] = char(bad[k] ^ (1 << (k % 8)));
    { std::ofstream(path, std::ios::binary | std::ios::trunc) << bad; }
    try {
      read_checkpoint(path, "");
    } catch (const std::runtime_error&) {
      ++refused;
    }
  }
  EXPECT_EQ(refused, int(good.size() - 12));
  // A truncated file.
  { std::ofstream(path, std::ios::binary | std::ios::trunc) << good.substr(0, good.size() / 2); }
  EXPECT_THROW(read_checkpoint(path, ""), std::runtime_error);
  fs::remove_all(d);
}

// A run of the paper's model writes the columns it always has; an optional pair law adds its
// stress part after the contact part, and only where the run uses it.
TEST(OutputFiles, TimeSeriesHasAStressPartPerPairLawInUse) {
  Config c;
  const TimeSeriesLayout plain(c);
  EXPECT_EQ(plain.columns().size(), 54u);  // 3 + 5 x 6 stress + 7 + 7 fabric + 7 cell and segment
  EXPECT_EQ(plain.column("lub_xx"), 3 + 3 * 6);
  EXPECT_EQ(plain.column("contact_yz"), 3 + 5 * 6 - 1);
  EXPECT_EQ(plain.column("eta_rel"), 3 + 5 * 6);
  EXPECT_THROW(plain.column("rep_xy"), std::invalid_argument);
  c.repulsion.enabled = true;
  c.repulsion.f0 = 1.0;
  const TimeSeriesLayout with(c);
  EXPECT_EQ(with.columns().size(), 60u);
  EXPECT_EQ(with.column("rep_xx"), 3 + 5 * 6);
  EXPECT_EQ(with.column("eta_rel"), 3 + 6 * 6);
  // The row follows the layout: each part in its columns.
  Sample s;
  s.stress.of(PairLaw::contact)(0, 1) = 2.0;
  s.stress.of(PairLaw::repulsion)(0, 1) = 3.0;
  s.stress.of(PairLaw::repulsion)(1, 0) = 5.0;  // (the symmetric part is written)
  const std::vector<double> row = with.row(s);
  ASSERT_EQ(row.size(), with.columns().size());
  EXPECT_EQ(row[std::size_t(with.column("contact_xy"))], 1.0);
  EXPECT_EQ(row[std::size_t(with.column("rep_xy"))], 4.0);
  EXPECT_EQ(row[std::size_t(with.column("sigma_xy"))], 5.0);
  EXPECT_EQ(plain.row(s)[std::size_t(plain.column("sigma_xy"))], 5.0);  // the total has every part
}

TEST(OutputFiles, ResumedTimeSeriesDropsATornRowButRefusesLostOrDuplicatedOnes) {
  const fs::path d = fresh("rheodem_test_series");
  const std::string path = (d / "timeseries.csv").string();
  const TimeSeriesLayout layout{Config{}};
  const std::size_t columns = layout.columns().size();
  auto row = [&](long step) {
    std::vector<double> r(columns, 0.25);
    r[0] = double(step);
    return r;
  };
  {
    TimeSeriesWriter w(path, layout);
    for (long s : {0, 10, 20, 30}) w.write(row(s));
  }
  std::ofstream(path, std::ios::app) << "40,0.5,0.1";  // a kill mid-row
  std::vector<std::vector<double>> kept;
  std::string note;
  {
    TimeSeriesWriter w(path, layout, /*resume_step=*/20, /*expected_rows=*/3, &kept, &note);
    EXPECT_EQ(kept.size(), 3u);
    EXPECT_NE(note.find("line 6: dropped a torn last row"), std::string::npos) << note;
    w.write(row(30));
  }
  EXPECT_EQ(read_timeseries(path, layout).size(), 4u);
  // The checkpoint counted 4 rows up to step 30; a series holding 3 has lost one.
  {
    TimeSeriesWriter w(path, layout);
    for (long s : {0, 10, 30}) w.write(row(s));
  }
  try {
    TimeSeriesWriter w(path, layout, 30, 4, &kept, &note);
    FAIL() << "a series with a lost row was resumed";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("rows were lost"), std::string::npos) << e.what();
  }
  // Damage before the last row is an error, not a torn row.
  { std::ofstream(path, std::ios::trunc) << slurp(path).substr(0, 0); }
  {
    TimeSeriesWriter w(path, layout);
    w.write(row(0));
  }
  std::ofstream(path, std::ios::app) << "10,zz\n20,0.5\n";
  EXPECT_THROW(TimeSeriesWriter(path, layout, 30, -1, &kept, &note), std::runtime_error);
  fs::remove_all(d);
}

TEST(OutputFiles, ADirectoryIsHeldByOneProcessAtATime) {
  const fs::path d = fresh("rheodem_test_lock");
  EXPECT_EQ(directory_holder(d.string()), 0);
  {
    const DirectoryLock lock(d.string());
    // Another process sees the holder's pid and cannot take the lock.
    const pid_t child = fork();
    if (child == 0) {
      int code = directory_holder(d.string()) == long(getppid()) ? 0 : 1;
      try {
        DirectoryLock again(d.string());
        code |= 2;
      } catch (const RunDirectoryError&) {
      }
      _exit(code);
    }
    int status = 0;
    waitpid(child, &status, 0);
    EXPECT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0) << "1: holder not seen, 2: lock taken twice";
  }
  EXPECT_EQ(directory_holder(d.string()), 0);
  const DirectoryLock after(d.string());  // released with its holder
  fs::remove_all(d);
}

TEST(OutputFiles, TomlLiteralsCarryAnyStringAndSweepNamesStayInside) {
  for (const std::string& nasty : {std::string("a\"b"), std::string("c:\\dir\\x"), std::string("tab\there"),
                                  std::string("new\nline"), std::string("'''"), std::string("\x01\x7f"),
                                  std::string("..")}) {
    const Config c = parse_config("", "case.toml", {"output.dir=" + toml_string(nasty)});
    EXPECT_EQ(c.output.dir, nasty);
  }
  EXPECT_EQ(axis_token("flow.type", "\"..\""), "--");
  EXPECT_EQ(axis_token("flow.type", "\".hidden\""), "-hidden");
  EXPECT_EQ(axis_token("flow.type", "\"\""), "-");
  EXPECT_EQ(axis_token("flow.type", "\"../../etc\""), "---..-etc");  // no separator left
}
