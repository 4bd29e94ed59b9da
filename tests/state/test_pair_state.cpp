// The pair laws' own per-pair states (state/pair_state.hpp), kept by ContactHistory and the
// checkpoint for any registered slot: carried through a re-sort that swaps a pair (with the
// slot's swap sign), through the stored form and back, forgotten with the contact, and read
// from checkpoints by name (an unknown name refused, version 7 files still read).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "forces/rolling_resistance.hpp"
#include "io/checkpoint.hpp"
#include "neighbours/pair_list.hpp"
#include "neighbours/spatial_order.hpp"
#include "state/contact_history.hpp"
#include "state/pair_state.hpp"

using namespace rheodem;

namespace {
constexpr std::size_t kRolling = std::size_t(state_index(PairStateSlot::rolling_spring));

// CRC-32 of zlib (reflected, polynomial 0xEDB88320), bit by bit: an independent check of
// the checkpoint's own.
std::uint32_t crc32_bitwise(const std::string& bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (const unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// `body` (a checkpoint without its CRC) written with its CRC.
void write_with_crc(const std::string& path, const std::string& body) {
  const std::uint32_t crc = crc32_bitwise(body);
  std::ofstream out(path, std::ios::binary);
  out.write(body.data(), std::streamsize(body.size()));
  out.write(reinterpret_cast<const char*>(&crc), sizeof crc);
}

// Four particles of which 0 and 2 touch.
struct Fixture {
  Box box = Box::triclinic(10, 10, 10);
  std::vector<Vec3> x = {{-0.55, 0.02, 0}, {3, 3, 3}, {0.5, 0, 0.01}, {0, -4, 2}};
  std::vector<double> r = {0.5, 0.5, 0.7, 0.7};
};
}  // namespace

TEST(PairState, EverySlotIsCarriedThroughASwappingSortAndTheStoredFormWithItsSwapSign) {
  // The tangential spring is the displacement of 1 relative to 2 (it flips with the pair);
  // the rolling spring is the same seen from either particle (kPairStateInfo: +1).
  EXPECT_EQ(kPairStateInfo[kRolling].swap_sign, 1.0);
  const Fixture f;
  NeighbourList nl(0.025, 0.2);
  nl.build(f.box, f.x, f.r);
  const int p02 = nl.pairs().first[0];
  ASSERT_EQ(nl.pairs().first[1] - p02, 1);
  ASSERT_EQ(nl.pairs().partner[p02], 2);
  ContactHistory h;
  h.resize(nl.pairs().size());
  EXPECT_FALSE(h.keeps(PairStateSlot::rolling_spring));
  h.of(PairStateSlot::rolling_spring).assign(std::size_t(nl.pairs().size()), Vec3{});
  const Vec3 u{0, 2e-5, -1e-5}, xi{0, 3e-4, 7e-4};
  h.spring[p02] = u;
  h.touching[p02] = 1;
  h.of(PairStateSlot::rolling_spring)[p02] = xi;

  // Reversed storage order: the pair becomes (1, 3) with the old particle 2 first.
  const std::vector<int> order = {3, 2, 1, 0};
  std::vector<Vec3> y(4);
  std::vector<double> ry(4);
  for (int k = 0; k < 4; ++k) {
    y[k] = f.x[order[k]];
    ry[k] = f.r[order[k]];
  }
  NeighbourList sorted(0.025, 0.2);
  sorted.build(f.box, y, ry);
  const ContactHistory moved = transfer_history(nl.pairs(), h, sorted.pairs(), inverse_permutation(order));
  const int q = sorted.pairs().first[1];
  ASSERT_EQ(sorted.pairs().partner[q], 3);
  ASSERT_TRUE(moved.keeps(PairStateSlot::rolling_spring));
  EXPECT_EQ(moved.spring[q], -1.0 * u);
  EXPECT_EQ(moved.at(PairStateSlot::rolling_spring, q), xi);
  // The physics behind the sign: the carried spring gives each physical particle the same
  // rolling couple (rolling_resistance.hpp) as before the sort.
  {
    const ContactParams cp{5e4, 5e4 * 2.0 / 7.0, 1.0};
    ContactParams rolls = cp;
    rolls.k_r = 0.3 * cp.k_n;
    rolls.mu_r = 0.1;
    const Vec3 n = (f.x[0] - f.x[2]) / norm(f.x[0] - f.x[2]);
    const double R = rolling_radius(f.r[0], f.r[2]);
    const PairForce before = rolling_couple(xi, n, R, rolls);
    const PairForce after = rolling_couple(moved.at(PairStateSlot::rolling_spring, q), -1.0 * n, R, rolls);
    EXPECT_GT(norm(before.torque1), 0.0);
    EXPECT_EQ(after.torque1, before.torque2);  // on the old particle 2, first member now
    EXPECT_EQ(after.torque2, before.torque1);
  }
  // Pairs that did not touch carry nothing.
  for (int k = 0; k < sorted.pairs().size(); ++k)
    if (k != q) {
      EXPECT_EQ(moved.at(PairStateSlot::rolling_spring, k), Vec3{}) << k;
    }

  // The stored form names the pair by ids (smaller first), each state as seen from it, and
  // restores it in either storage order.
  const std::vector<int> ids_after = order;  // storage k holds id order[k]
  const std::vector<StoredContact> stored = stored_contacts(sorted.pairs(), moved, ids_after);
  ASSERT_EQ(stored.size(), 1u);
  EXPECT_EQ(stored[0].i, 0);
  EXPECT_EQ(stored[0].j, 2);
  EXPECT_EQ(stored[0].spring, u);
  EXPECT_EQ(stored[0].state[kRolling], xi);
  ContactHistory back;
  EXPECT_EQ(restore_contacts(nl.pairs(), stored, std::vector<int>{0, 1, 2, 3}, back), 0);
  EXPECT_EQ(back.spring[p02], u);
  EXPECT_EQ(back.at(PairStateSlot::rolling_spring, p02), xi);
  // A slot zero in every stored contact is not kept.
  std::vector<StoredContact> none = stored;
  none[0].state[kRolling] = Vec3{};
  ContactHistory without;
  restore_contacts(nl.pairs(), none, std::vector<int>{0, 1, 2, 3}, without);
  EXPECT_FALSE(without.keeps(PairStateSlot::rolling_spring));
}

TEST(PairState, CheckpointsNameEachStateReadVersionSevenAndRefuseAnUnknownName) {
  SimulationSnapshot snap;
  Particles& p = snap.particles;
  p.add({0, 0, 0}, 0.5, 0, 1.0);
  p.add({0.99, 0, 0}, 0.5, 1, 1.0);
  snap.reference_positions = p.position;
  snap.lattice = snap.initial_lattice = snap.reference_lattice = Box::triclinic(5, 5, 5).lattice();
  StoredContact c;
  c.i = 0;
  c.j = 1;
  c.spring = {0, 1e-5, 0};
  c.touching = 1;
  c.state[kRolling] = {0, 0, 4e-4};
  snap.contacts = {c};
  const std::string dir = std::filesystem::temp_directory_path().string();
  const std::string path = dir + "/rheodem_pair_state.chk";
  write_checkpoint(path, snap, "sig", 0);
  std::string bytes = read_bytes(path);
  // The checkpoint's own CRC is zlib's CRC-32.
  std::uint32_t stored_crc;
  std::memcpy(&stored_crc, bytes.data() + bytes.size() - 4, 4);
  std::string body = bytes.substr(0, bytes.size() - 4);
  EXPECT_EQ(stored_crc, crc32_bitwise(body));
  std::uint32_t version;
  std::memcpy(&version, body.data() + 8, 4);
  EXPECT_EQ(version, 8u);
  EXPECT_EQ(read_checkpoint(path, "sig", nullptr).contacts.at(0).state[kRolling], c.state[kRolling]);

  // The states follow the contacts as: count (u32), then per state its name (u64 length,
  // the bytes) and a vector per contact.
  const std::string name = kPairStateInfo[kRolling].name;
  const std::size_t at = body.find(name);
  ASSERT_NE(at, std::string::npos);
  ASSERT_GE(at, 12u);

  // A name this build does not know is refused, naming it.
  std::string unknown = body;
  unknown[at] = 'X';
  write_with_crc(path, unknown);
  try {
    read_checkpoint(path, "sig", nullptr);
    ADD_FAILURE() << "an unknown per-pair state was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'X" + name.substr(1) + "'"), std::string::npos) << e.what();
  }

  // Version 7: the rolling springs right after the contacts, unnamed.
  std::string v7 = body.substr(0, at - 12) + body.substr(at + name.size());
  const std::uint32_t seven = 7;
  std::memcpy(v7.data() + 8, &seven, 4);
  write_with_crc(path, v7);
  const SimulationSnapshot old = read_checkpoint(path, "sig", nullptr);
  ASSERT_EQ(old.contacts.size(), 1u);
  EXPECT_EQ(old.contacts[0].spring, c.spring);
  EXPECT_EQ(old.contacts[0].state[kRolling], c.state[kRolling]);

  // Without any state: version 6, which builds before the states read.
  snap.contacts[0].state[kRolling] = Vec3{};
  write_checkpoint(path, snap, "sig", 0);
  bytes = read_bytes(path);
  std::memcpy(&version, bytes.data() + 8, 4);
  EXPECT_EQ(version, 6u);
  std::filesystem::remove(path);
}
