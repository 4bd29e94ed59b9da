#include "io/checkpoint.hpp"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <type_traits>

namespace rheodem {

namespace {
constexpr char kMagic[8] = {'R', 'H', 'E', 'O', 'C', 'K', 'P', 'T'};
// Version 4 stores particle ids (the storage order follows the spatial sort) and
// contacts by id; version 3 files (ids equal to storage indices) are still read.
// Version 5 appends the clock of a stress-controlled run (time, strain, dt, rate).
constexpr std::uint32_t kVersion = 5;
constexpr std::uint32_t kOldestVersion = 3;

class Writer {
 public:
  explicit Writer(std::ofstream& out) : out_(out) {}
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    pod(std::uint64_t(v.size()));
    if (!v.empty()) out_.write(reinterpret_cast<const char*>(v.data()), sizeof(T) * v.size());
  }
  void str(const std::string& s) {
    pod(std::uint64_t(s.size()));
    out_.write(s.data(), std::streamsize(s.size()));
  }

 private:
  std::ofstream& out_;
};

class Reader {
 public:
  Reader(std::ifstream& in, const std::string& path) : in_(in), path_(path) {}
  template <class T>
  T pod() {
    T v;
    in_.read(reinterpret_cast<char*>(&v), sizeof(T));
    check();
    return v;
  }
  template <class T>
  std::vector<T> vec() {
    const auto n = pod<std::uint64_t>();
    if (n > (1ull << 34)) throw std::runtime_error(path_ + ": corrupt checkpoint (array size)");
    std::vector<T> v(n);
    if (n) in_.read(reinterpret_cast<char*>(v.data()), std::streamsize(sizeof(T) * n));
    check();
    return v;
  }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    if (n > (1ull << 30)) throw std::runtime_error(path_ + ": corrupt checkpoint (string size)");
    std::string s(n, '\0');
    in_.read(s.data(), std::streamsize(n));
    check();
    return s;
  }

 private:
  void check() {
    if (!in_) throw std::runtime_error(path_ + ": checkpoint is truncated");
  }
  std::ifstream& in_;
  std::string path_;
};
}  // namespace

void write_checkpoint(const std::string& path, const SimulationSnapshot& s,
                      const std::string& signature) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(tmp + ": cannot write the checkpoint");
    Writer w(out);
    out.write(kMagic, sizeof kMagic);
    w.pod(kVersion);
    w.str(signature);
    w.pod(s.step);
    w.pod(s.initial_lattice);
    w.pod(s.lattice);
    w.pod(s.velocity_gradient);
    w.pod(s.reference_lattice);
    w.pod(s.neighbour_builds);
    const Particles& p = s.particles;
    w.vec(p.position);
    w.vec(p.velocity);
    w.vec(p.angular_velocity);
    w.vec(p.force);
    w.vec(p.torque);
    w.vec(p.radius);
    w.vec(p.mass);
    w.vec(p.inertia);
    w.vec(p.type);
    w.vec(p.id);
    w.vec(s.reference_positions);
    // Field by field: the struct's padding bytes are not part of the state.
    w.pod(std::uint64_t(s.contacts.size()));
    for (const StoredContact& c : s.contacts) {
      w.pod(c.i);
      w.pod(c.j);
      w.pod(c.spring);
      w.pod(c.touching);
      w.pod(c.sliding);
    }
    w.pod(s.time);
    w.pod(s.strain);
    w.pod(s.dt);
    w.pod(s.rate);
    if (!out) throw std::runtime_error(tmp + ": writing the checkpoint failed");
  }
  std::filesystem::rename(tmp, path);
}

bool is_checkpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[8];
  in.read(magic, sizeof magic);
  return in && std::memcmp(magic, kMagic, sizeof magic) == 0;
}

SimulationSnapshot read_checkpoint(const std::string& path, const std::string& signature) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": no checkpoint to resume from");
  char magic[8];
  in.read(magic, sizeof magic);
  if (!in || std::memcmp(magic, kMagic, sizeof magic) != 0)
    throw std::runtime_error(path + ": not a rheodem checkpoint");
  Reader r(in, path);
  const auto version = r.pod<std::uint32_t>();
  if (version < kOldestVersion || version > kVersion)
    throw std::runtime_error(path + ": checkpoint version " + std::to_string(version) +
                             ", this rheodem reads versions " + std::to_string(kOldestVersion) +
                             " to " + std::to_string(kVersion));
  const std::string stored = r.str();
  if (!signature.empty() && stored != signature)
    throw std::runtime_error(path +
                             ": checkpoint was written with different physical parameters; "
                             "resume needs the same configuration (only run.strain, run.window, "
                             "run.threads, neighbours.sort and output settings may change).\n  checkpoint: " +
                             stored + "\n  now:        " + signature);
  SimulationSnapshot s;
  s.step = r.pod<long>();
  s.initial_lattice = r.pod<Mat3>();
  s.lattice = r.pod<Mat3>();
  s.velocity_gradient = r.pod<Mat3>();
  s.reference_lattice = r.pod<Mat3>();
  s.neighbour_builds = r.pod<long>();
  Particles& p = s.particles;
  p.position = r.vec<Vec3>();
  p.velocity = r.vec<Vec3>();
  p.angular_velocity = r.vec<Vec3>();
  p.force = r.vec<Vec3>();
  p.torque = r.vec<Vec3>();
  p.radius = r.vec<double>();
  p.mass = r.vec<double>();
  p.inertia = r.vec<double>();
  p.type = r.vec<int>();
  if (version >= 4) {
    p.id = r.vec<int>();
  } else {
    p.id.resize(p.type.size());
    for (std::size_t k = 0; k < p.id.size(); ++k) p.id[k] = int(k);
  }
  s.reference_positions = r.vec<Vec3>();
  const auto ncontacts = r.pod<std::uint64_t>();
  if (ncontacts > (1ull << 34)) throw std::runtime_error(path + ": corrupt checkpoint (contacts)");
  s.contacts.resize(ncontacts);
  for (StoredContact& c : s.contacts) {
    c.i = r.pod<int>();
    c.j = r.pod<int>();
    c.spring = r.pod<Vec3>();
    c.touching = r.pod<std::uint8_t>();
    c.sliding = r.pod<std::uint8_t>();
  }
  if (version >= 5) {
    s.time = r.pod<double>();
    s.strain = r.pod<double>();
    s.dt = r.pod<double>();
    s.rate = r.pod<double>();
  }
  const std::size_t n = p.position.size();
  if (!consistent(p) || s.reference_positions.size() != n)
    throw std::runtime_error(path + ": corrupt checkpoint (array sizes differ or ids are not 1..N)");
  for (const StoredContact& c : s.contacts)
    if (c.i < 0 || c.j < 0 || std::size_t(c.i) >= n || std::size_t(c.j) >= n || c.i == c.j)
      throw std::runtime_error(path + ": corrupt checkpoint (a contact names no particle)");
  return s;
}

}  // namespace rheodem
