#include "io/dump.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "io/output_file.hpp"

namespace rheodem {

void write_dump_frame(std::ostream& out, long timestep, const Box& box, const Particles& p,
                      int precision) {
  const Mat3& h = box.lattice();
  const Vec3 o = box.origin();
  char buf[512];
  out << "ITEM: TIMESTEP\n" << timestep << "\nITEM: NUMBER OF ATOMS\n" << p.size() << "\n";
  if (h(1, 0) == 0.0 && h(2, 0) == 0.0 && h(2, 1) == 0.0) {
    // Restricted triclinic (LAMMPS's own cells): bounds of the enclosing box and tilts.
    const double xy = h(0, 1), xz = h(0, 2), yz = h(1, 2);
    const double xlo = o.x, xhi = o.x + h(0, 0), ylo = o.y, yhi = o.y + h(1, 1);
    const double zlo = o.z, zhi = o.z + h(2, 2);
    const double lo_x = xlo + std::min({0.0, xy, xz, xy + xz});
    const double hi_x = xhi + std::max({0.0, xy, xz, xy + xz});
    const double lo_y = ylo + std::min(0.0, yz);
    const double hi_y = yhi + std::max(0.0, yz);
    out << "ITEM: BOX BOUNDS xy xz yz pp pp pp\n";
    std::snprintf(buf, sizeof buf, "%.*g %.*g %.*g\n%.*g %.*g %.*g\n%.*g %.*g %.*g\n", 17, lo_x, 17,
                  hi_x, 17, xy, 17, lo_y, 17, hi_y, 17, xz, 17, zlo, 17, zhi, 17, yz);
  } else {
    // General triclinic (a rotated Kraynik-Reinelt cell): LAMMPS's "abc origin" form, one
    // lattice vector and one origin coordinate per line; positions stay in the lab frame.
    out << "ITEM: BOX BOUNDS abc origin pp pp pp\n";
    std::snprintf(buf, sizeof buf, "%.*g %.*g %.*g %.*g\n%.*g %.*g %.*g %.*g\n%.*g %.*g %.*g %.*g\n", 17,
                  h(0, 0), 17, h(1, 0), 17, h(2, 0), 17, o.x, 17, h(0, 1), 17, h(1, 1), 17, h(2, 1), 17,
                  o.y, 17, h(0, 2), 17, h(1, 2), 17, h(2, 2), 17, o.z);
  }
  out << buf;
  out << "ITEM: ATOMS id type radius x y z vx vy vz omegax omegay omegaz\n";
  // Rows in id order, whatever the storage order (ids are 1-based in the file).
  const std::vector<int> index = p.index_of_id();
  for (std::size_t k = 0; k < p.size(); ++k) {
    const std::size_t i = std::size_t(index[k]);
    const Vec3& x = p.position[i];
    const Vec3& v = p.velocity[i];
    const Vec3& w = p.angular_velocity[i];
    std::snprintf(buf, sizeof buf, "%zu %d %.*g %.*g %.*g %.*g %.*g %.*g %.*g %.*g %.*g %.*g\n",
                  k + 1, p.type[i], precision, p.radius[i], precision, x.x, precision, x.y,
                  precision, x.z, precision, v.x, precision, v.y, precision, v.z, precision, w.x,
                  precision, w.y, precision, w.z);
    out << buf;
  }
}

namespace {
[[noreturn]] void fail(const std::string& path, int line, const std::string& what) {
  throw std::runtime_error(path + ":" + std::to_string(line) + ": " + what);
}
}  // namespace

DumpFrame read_dump(const std::string& path, double density) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw std::runtime_error(path + (std::filesystem::exists(path, ec) ? ": not a regular file; expected a state file (LAMMPS dump)"
                                                                      : ": no such state file"));
  const auto file_size = std::filesystem::file_size(path, ec);
  std::ifstream in(path);
  if (!in || ec) throw std::runtime_error(path + ": cannot open the state file");
  DumpFrame f;
  std::string line;
  int ln = 0;
  auto next = [&](const char* what) {
    if (!std::getline(in, line)) fail(path, ln + 1, std::string("file ends before ") + what);
    ++ln;
    return line;
  };
  if (next("the header").rfind("ITEM: TIMESTEP", 0) != 0) fail(path, ln, "expected 'ITEM: TIMESTEP'");
  {
    const std::string t = next("the timestep");
    char* end = nullptr;
    errno = 0;
    f.timestep = std::strtol(t.c_str(), &end, 10);
    if (end == t.c_str() || *end != '\0' || errno == ERANGE) fail(path, ln, "expected the timestep (an integer), got '" + t.substr(0, 80) + "'");
  }
  if (next("the atom count") != "ITEM: NUMBER OF ATOMS") fail(path, ln, "expected 'ITEM: NUMBER OF ATOMS'");
  long n = 0;
  {
    const std::string t = next("the atom count");
    char* end = nullptr;
    errno = 0;
    n = std::strtol(t.c_str(), &end, 10);
    if (end == t.c_str() || *end != '\0' || errno == ERANGE)
      fail(path, ln, "expected the number of atoms, got '" + t.substr(0, 80) + "'");
  }
  if (n <= 0) fail(path, ln, "expected a positive number of atoms");
  // An atom's line holds 12 numbers: at least 24 characters. A count the file cannot hold
  // is refused before anything is allocated for it.
  if (double(n) > double(file_size) / 24.0)
    fail(path, ln, std::to_string(n) + " atoms claimed, but a file of " + std::to_string(file_size) +
                       " bytes holds at most " + std::to_string(file_size / 24));
  const std::string bounds = next("the box bounds");
  if (bounds.rfind("ITEM: BOX BOUNDS", 0) != 0) fail(path, ln, "expected 'ITEM: BOX BOUNDS'");
  Vec3 lowest;  // the file's lowest cell corner
  if (bounds.find("abc origin") != std::string::npos) {
    Mat3 h;
    for (int k = 0; k < 3; ++k) {
      std::istringstream ss(next("the box vectors"));
      ss >> h(0, k) >> h(1, k) >> h(2, k) >> lowest[k];
      if (!ss) fail(path, ln, "expected a lattice vector and an origin coordinate (ax ay az ox)");
    }
    if (!(determinant(h) > 0.0) || !std::isfinite(determinant(h)))
      fail(path, ln, "the lattice vectors must span a positive, finite volume");
    try {
      f.box = Box(h);
    } catch (const std::exception& e) {
      fail(path, ln, std::string("these lattice vectors make no cell: ") + e.what());
    }
  } else {
    const bool tilted = bounds.find("xy xz yz") != std::string::npos;
    double b[3][3] = {};
    for (int k = 0; k < 3; ++k) {
      std::istringstream ss(next("the box bounds"));
      ss >> b[k][0] >> b[k][1];
      if (tilted) ss >> b[k][2];
      if (!ss) fail(path, ln, "expected box bounds (lo hi" + std::string(tilted ? " tilt)" : ")"));
    }
    for (const auto& row : b)
      for (double v : row)
        if (!std::isfinite(v)) fail(path, ln, "box bounds and tilts must be finite numbers");
    const double xy = b[0][2], xz = b[1][2], yz = b[2][2];
    if (!(b[0][1] > b[0][0] && b[1][1] > b[1][0] && b[2][1] > b[2][0]))
      fail(path, ln, "every box bound needs hi > lo");
    const double xlo = b[0][0] - std::min({0.0, xy, xz, xy + xz});
    const double xhi = b[0][1] - std::max({0.0, xy, xz, xy + xz});
    const double ylo = b[1][0] - std::min(0.0, yz);
    const double yhi = b[1][1] - std::max(0.0, yz);
    try {
      f.box = Box::triclinic(xhi - xlo, yhi - ylo, b[2][1] - b[2][0], xy, xz, yz);
    } catch (const std::exception& e) {
      fail(path, ln, std::string("these bounds and tilts make no cell: ") + e.what());
    }
    lowest = {xlo, ylo, b[2][0]};
  }
  const std::string atoms = next("the atom columns");
  const std::string expected = "ITEM: ATOMS id type radius x y z vx vy vz omegax omegay omegaz";
  if (atoms != expected) fail(path, ln, "expected '" + expected + "'");
  // The stored cell is centred on the origin; the file's offset is applied on read.
  const Vec3 offset = f.box.origin() - lowest;
  std::vector<int> seen(n, 0);
  std::vector<std::array<double, 10>> rows(n);
  std::vector<int> types(n);
  for (long k = 0; k < n; ++k) {
    std::istringstream ss(next("all atoms are read"));
    long id;
    int type;
    std::array<double, 10> v{};
    ss >> id >> type;
    for (double& x : v) ss >> x;
    if (!ss) fail(path, ln, "expected 12 numbers: id type radius x y z vx vy vz omegax omegay omegaz");
    if (id < 1 || id > n) fail(path, ln, "atom id " + std::to_string(id) + " outside 1.." + std::to_string(n));
    if (seen[id - 1]++) fail(path, ln, "atom id " + std::to_string(id) + " appears twice");
    if (type != 1 && type != 2) fail(path, ln, "atom type must be 1 (small) or 2 (large)");
    if (!(v[0] > 0.0) || !std::isfinite(v[0])) fail(path, ln, "radius must be a positive finite number");
    for (double x : v)
      if (!std::isfinite(x)) fail(path, ln, "positions and velocities must be finite numbers");
    rows[id - 1] = v;
    types[id - 1] = type;
  }
  // One frame only: a trajectory's later frames would otherwise be ignored without a word.
  while (std::getline(in, line)) {
    ++ln;
    if (line.empty()) continue;
    if (line.rfind("ITEM: TIMESTEP", 0) == 0)
      fail(path, ln, "a second frame begins here: a state file holds one frame (write one with `rheodem init`, "
                     "or cut the frame you want out of the trajectory)");
    fail(path, ln, "unexpected text after the last atom: '" + line.substr(0, 80) + "'");
  }
  for (long i = 0; i < n; ++i) {
    const auto& v = rows[i];
    f.particles.add(Vec3{v[1], v[2], v[3]} + offset, v[0], types[i], density);
    f.particles.velocity[i] = {v[4], v[5], v[6]};
    f.particles.angular_velocity[i] = {v[7], v[8], v[9]};
  }
  return f;
}

std::string dump_frame(long timestep, const Box& box, const Particles& p, int precision) {
  std::ostringstream out;
  write_dump_frame(out, timestep, box, p, precision);
  return out.str();
}

void truncate_dump(const std::string& path, long last_step) {
  std::ifstream in(path);
  if (!in) return;
  std::ostringstream keep;
  std::string line;
  bool expect_step = false;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (expect_step) {
      char* end = nullptr;
      const long step = std::strtol(line.c_str(), &end, 10);
      if (end == line.c_str() || *end != '\0') {
        // A frame torn by a kill: nothing after it was written.
        if (in.eof()) break;
        throw std::runtime_error(path + ":" + std::to_string(line_no) + ": expected a timestep, found '" +
                                 line.substr(0, 80) + "'");
      }
      if (step > last_step) break;
      expect_step = false;
      keep << "ITEM: TIMESTEP\n";
    }
    if (line == "ITEM: TIMESTEP") {
      expect_step = true;
      continue;
    }
    keep << line << '\n';
  }
  in.close();
  replace_file(path, keep.str());
}

}  // namespace rheodem
