// Binary checkpoints: the exact bits of a SimulationSnapshot plus the signature of the
// configuration that produced it, written atomically (temporary file + rename), so a
// resumed run continues bit for bit.
#pragma once

#include <string>

#include "sim/simulation.hpp"

namespace rheodem {

void write_checkpoint(const std::string& path, const SimulationSnapshot& s,
                      const std::string& signature);

// Throws with a clear message when the file is missing, truncated, of another
// version, or was written by a configuration with a different signature (an empty
// signature accepts any: for starting a new flow from another run's state).
SimulationSnapshot read_checkpoint(const std::string& path, const std::string& signature);

// True if the file starts like a rheodem checkpoint.
bool is_checkpoint(const std::string& path);

}  // namespace rheodem
