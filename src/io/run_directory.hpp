// The directory a run writes into. One process at a time holds it (an advisory lock on
// its `.lock` file, which the kernel drops when the process ends, however it ends), and
// a new run never silently mixes its files with another run's: it refuses a directory
// holding results unless told to resume them or to replace them.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace rheodem {

// The directory is held by another process, or holds results it was not told to reuse.
class RunDirectoryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class DirectoryLock {
 public:
  // Creates `dir` if needed and locks it; throws RunDirectoryError naming the process
  // that holds it.
  explicit DirectoryLock(const std::string& dir);
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;
  ~DirectoryLock();

 private:
  int fd_ = -1;
};

// The process id holding the directory's lock, or 0 when none does (or there is no
// directory).
long directory_holder(const std::string& dir);

// The results of a run found in `dir` (its files and plots folder), by name.
std::vector<std::string> run_results(const std::string& dir);

// Removes every result run_results() lists.
void remove_run_results(const std::string& dir);

}  // namespace rheodem
