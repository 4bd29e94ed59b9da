// Files that a run writes, written so that nothing is lost and nothing fails silently:
// every write is checked and a failure names the file and the reason (OutputError);
// whole files are replaced atomically (a temporary beside them, synced, renamed over
// them, and the directory synced), so a kill at any moment leaves the old version or
// the new one; append-only files (time series, trajectories) have explicit sync points.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace rheodem {

// A write that failed (full disk, file-size limit, permissions, a closed device).
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Replaces `path` by `contents`: readers see either the old file or the whole new one.
// The temporary is `path`.tmp.PID (a kill can leave one behind; it is never read).
// Through a symbolic link it replaces the file linked to; a device or a pipe (which
// cannot be replaced) is written into directly.
void replace_file(const std::string& path, std::string_view contents);

// An append-only file. Writes go straight to the kernel (nothing is buffered in the
// process), so a killed process loses nothing it wrote; sync() makes them durable.
class AppendFile {
 public:
  AppendFile() = default;
  // Opens `path` for appending, emptied first when `truncate`.
  AppendFile(const std::string& path, bool truncate);
  AppendFile(AppendFile&& other) noexcept;
  AppendFile& operator=(AppendFile&& other) noexcept;
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  ~AppendFile();

  void write(std::string_view data);
  void sync();
  bool is_open() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }

 private:
  int fd_ = -1;
  std::string path_;
};

}  // namespace rheodem
