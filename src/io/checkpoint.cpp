#include "io/checkpoint.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <type_traits>

#include <zlib.h>

#include "io/output_file.hpp"

namespace rheodem {

namespace {
constexpr char kMagic[8] = {'R', 'H', 'E', 'O', 'C', 'K', 'P', 'T'};
// Version 4 stores particle ids (the storage order follows the spatial sort) and
// contacts by id; version 3 files (ids equal to storage indices) are still read.
// Version 5 appends the clock of a stress-controlled run (time, strain, dt, rate).
// Version 6 appends the number of time-series rows the run had written, and ends with
// the CRC-32 (zlib) of every byte before it.
// Version 7 adds, after the contacts, each contact's rolling spring (rolling resistance).
// Version 8 stores instead the pair laws' own states (state/pair_state.hpp) by name: their
// count, then for each its name and a vector per contact. Version 7 files are still read.
// A checkpoint is written in the oldest version that holds its state: a run whose laws
// keep no state of their own writes version 6, which earlier builds read.
constexpr std::uint32_t kVersion = 8;
constexpr std::uint32_t kOldestVersion = 3;

class Writer {
 public:
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    pod(std::uint64_t(v.size()));
    if (!v.empty()) bytes_.append(reinterpret_cast<const char*>(v.data()), sizeof(T) * v.size());
  }
  void str(const std::string& s) {
    pod(std::uint64_t(s.size()));
    bytes_.append(s);
  }
  void raw(const char* p, std::size_t n) { bytes_.append(p, n); }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

// Reads from the file's bytes; every size is checked against what is left, so a damaged
// length cannot make it allocate more than the file holds.
class Reader {
 public:
  Reader(const std::string& bytes, std::size_t end, const std::string& path)
      : bytes_(bytes), end_(end), path_(path) {}
  template <class T>
  T pod() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  template <class T>
  std::vector<T> vec() {
    const auto n = pod<std::uint64_t>();
    if (n > (end_ - at_) / sizeof(T)) throw std::runtime_error(path_ + ": checkpoint is truncated or damaged (an array longer than the file)");
    std::vector<T> v(n);
    if (n) std::memcpy(static_cast<void*>(v.data()), bytes_.data() + at_, sizeof(T) * n);
    at_ += sizeof(T) * n;
    return v;
  }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    need(n);
    std::string s = bytes_.substr(at_, n);
    at_ += n;
    return s;
  }
  std::size_t left() const { return end_ - at_; }
  void skip(std::size_t n) {
    need(n);
    at_ += n;
  }

 private:
  void need(std::uint64_t n) const {
    if (n > end_ - at_) throw std::runtime_error(path_ + ": checkpoint is truncated");
  }
  const std::string& bytes_;
  std::size_t end_;
  std::size_t at_ = 0;
  std::string path_;
};

std::uint32_t crc_of(const char* p, std::size_t n) {
  uLong crc = crc32(0L, Z_NULL, 0);
  while (n > 0) {
    const uInt chunk = uInt(std::min<std::size_t>(n, 1u << 30));
    crc = crc32(crc, reinterpret_cast<const Bytef*>(p), chunk);
    p += chunk;
    n -= chunk;
  }
  return std::uint32_t(crc);
}

std::string read_all(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::runtime_error(path + ": no checkpoint to resume from");
  if (!fs::is_regular_file(path, ec)) throw std::runtime_error(path + ": not a regular file, not a checkpoint");
  const auto size = fs::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  std::string bytes(ec ? 0 : std::size_t(size), '\0');
  if (!ec && in) in.read(bytes.data(), std::streamsize(size));
  if (ec || !in) throw std::runtime_error(path + ": cannot read the checkpoint");
  return bytes;
}
}  // namespace

void write_checkpoint(const std::string& path, const SimulationSnapshot& s, const std::string& signature,
                      long series_rows) {
  std::vector<int> kept;  // the state slots held by some contact
  for (int k = 0; k < kPairStateSlots; ++k)
    if (std::any_of(s.contacts.begin(), s.contacts.end(),
                    [k](const StoredContact& c) { return c.state[std::size_t(k)] != Vec3{}; }))
      kept.push_back(k);
  Writer w;
  w.raw(kMagic, sizeof kMagic);
  w.pod(kept.empty() ? std::uint32_t(6) : kVersion);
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
  if (!kept.empty()) {
    w.pod(std::uint32_t(kept.size()));
    for (const int k : kept) {
      w.str(kPairStateInfo[std::size_t(k)].name);
      for (const StoredContact& c : s.contacts) w.pod(c.state[std::size_t(k)]);
    }
  }
  w.pod(s.time);
  w.pod(s.strain);
  w.pod(s.dt);
  w.pod(s.rate);
  w.pod(std::int64_t(series_rows));
  w.pod(crc_of(w.bytes().data(), w.bytes().size()));
  replace_file(path, w.bytes());
}

bool is_checkpoint(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  std::ifstream in(path, std::ios::binary);
  char magic[8];
  in.read(magic, sizeof magic);
  return in && std::memcmp(magic, kMagic, sizeof magic) == 0;
}

SimulationSnapshot read_checkpoint(const std::string& path, const std::string& signature, long* series_rows) {
  const std::string bytes = read_all(path);
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw std::runtime_error(path + ": not a rheodem checkpoint");
  std::size_t end = bytes.size();
  std::uint32_t version = 0;
  {
    Reader head(bytes, end, path);
    head.skip(sizeof kMagic);
    version = head.pod<std::uint32_t>();
  }
  if (version < kOldestVersion || version > kVersion)
    throw std::runtime_error(path + ": checkpoint version " + std::to_string(version) +
                             ", this rheodem reads versions " + std::to_string(kOldestVersion) +
                             " to " + std::to_string(kVersion));
  if (version >= 6) {
    if (end < sizeof kMagic + 8) throw std::runtime_error(path + ": checkpoint is truncated");
    end -= sizeof(std::uint32_t);
    std::uint32_t stored_crc;
    std::memcpy(&stored_crc, bytes.data() + end, sizeof stored_crc);
    if (crc_of(bytes.data(), end) != stored_crc)
      throw std::runtime_error(path + ": checkpoint is damaged (its CRC-32 does not match its contents): "
                               "resume from an earlier copy or rerun");
  }
  Reader r(bytes, end, path);
  r.skip(sizeof kMagic + sizeof(std::uint32_t));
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
  constexpr std::size_t kContactBytes = 2 * sizeof(int) + sizeof(Vec3) + 2;
  if (ncontacts > r.left() / kContactBytes) throw std::runtime_error(path + ": checkpoint is truncated or damaged (contacts)");
  s.contacts.resize(ncontacts);
  for (StoredContact& c : s.contacts) {
    c.i = r.pod<int>();
    c.j = r.pod<int>();
    c.spring = r.pod<Vec3>();
    c.touching = r.pod<std::uint8_t>();
    c.sliding = r.pod<std::uint8_t>();
  }
  // The pair laws' own states: version 7 holds the rolling springs alone, version 8 names them.
  const auto read_state = [&](int k, const std::string& name) {
    if (ncontacts > r.left() / sizeof(Vec3))
      throw std::runtime_error(path + ": checkpoint is truncated or damaged (" + name + ")");
    for (StoredContact& c : s.contacts) c.state[std::size_t(k)] = r.pod<Vec3>();
  };
  if (version == 7) read_state(state_index(PairStateSlot::rolling_spring), "rolling springs");
  if (version >= 8) {
    const auto slots = r.pod<std::uint32_t>();
    if (slots > std::uint32_t(kPairStateSlots))
      throw std::runtime_error(path + ": checkpoint is damaged (" + std::to_string(slots) +
                               " per-pair states; this rheodem knows " + std::to_string(kPairStateSlots) + ")");
    for (std::uint32_t m = 0; m < slots; ++m) {
      const std::string name = r.str();
      const int k = pair_state_index(name);
      if (k < 0)
        throw std::runtime_error(path + ": checkpoint holds the per-pair state '" + name +
                                 "' of a pair law this rheodem does not know (src/state/pair_state.hpp)");
      read_state(k, name);
    }
  }
  if (version >= 5) {
    s.time = r.pod<double>();
    s.strain = r.pod<double>();
    s.dt = r.pod<double>();
    s.rate = r.pod<double>();
  }
  const long rows = version >= 6 ? long(r.pod<std::int64_t>()) : -1;
  if (series_rows) *series_rows = rows;
  if (r.left() != 0) throw std::runtime_error(path + ": checkpoint is damaged (" + std::to_string(r.left()) + " bytes past its end)");
  const std::size_t n = p.position.size();
  if (!consistent(p) || s.reference_positions.size() != n)
    throw std::runtime_error(path + ": corrupt checkpoint (array sizes differ or ids are not 0..N-1)");
  for (const StoredContact& c : s.contacts)
    if (c.i < 0 || c.j < 0 || std::size_t(c.i) >= n || std::size_t(c.j) >= n || c.i == c.j)
      throw std::runtime_error(path + ": corrupt checkpoint (a contact names no particle)");
  return s;
}

}  // namespace rheodem
