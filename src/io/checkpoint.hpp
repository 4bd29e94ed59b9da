// Binary checkpoints: the exact bits of a SimulationSnapshot plus the signature of the
// configuration that produced it and the number of time-series rows written by then,
// ending with a CRC-32 of the whole, written atomically (a synced temporary renamed over
// the old file), so a resumed run continues bit for bit and a damaged file is refused.
#pragma once

#include <string>

#include "state/snapshot.hpp"

namespace rheodem {

// Throws OutputError (io/output_file.hpp) when the file cannot be written.
void write_checkpoint(const std::string& path, const SimulationSnapshot& s,
                      const std::string& signature, long series_rows = -1);

// Throws with a clear message when the file is missing, truncated, damaged (CRC), of
// another version, or was written by a configuration with a different signature (an
// empty signature accepts any: for starting a new flow from another run's state).
// `series_rows` receives the rows the run had written (-1: a checkpoint older than that).
SimulationSnapshot read_checkpoint(const std::string& path, const std::string& signature,
                                   long* series_rows = nullptr);

// True if the file starts like a rheodem checkpoint.
bool is_checkpoint(const std::string& path);

}  // namespace rheodem
