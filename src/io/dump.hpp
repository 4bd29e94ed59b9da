// LAMMPS-style text dumps (triclinic "BOX BOUNDS xy xz yz pp pp pp" header,
// columns id type radius x y z vx vy vz omegax omegay omegaz), which OVITO opens as a
// trajectory. The same format, written with 17 significant digits, stores the
// initial states made by `rheodem init`.
#pragma once

#include <iosfwd>
#include <string>

#include "box/box.hpp"
#include "state/particles.hpp"

namespace rheodem {

void write_dump_frame(std::ostream& out, long timestep, const Box& box, const Particles& p,
                      int precision = 10);
// The same frame as text.
std::string dump_frame(long timestep, const Box& box, const Particles& p, int precision = 10);

struct DumpFrame {
  long timestep = 0;
  Box box;
  Particles particles;
};

// Reads a one-frame dump (a state file); every problem names the file and line: a
// file that is not regular, an atom count the file cannot hold, a non-finite number,
// a second frame.
DumpFrame read_dump(const std::string& path, double density);

// Keeps the frames of a trajectory file up to `last_step` (for resumed runs), replacing
// the file atomically; a frame torn at the end of the file is dropped.
void truncate_dump(const std::string& path, long last_step);

}  // namespace rheodem
