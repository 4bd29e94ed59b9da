#include "io/output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <utility>

namespace rheodem {

namespace {
[[noreturn]] void fail(const std::string& path, const char* what, int err) {
  throw OutputError(path + ": " + what + ": " + std::strerror(err));
}

void write_all(int fd, std::string_view data, const std::string& path) {
  while (!data.empty()) {
    const ssize_t n = ::write(fd, data.data(), data.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(path, "cannot write", errno);
    }
    if (n == 0) fail(path, "cannot write", EIO);
    data.remove_prefix(std::size_t(n));
  }
}

std::string parent_of(const std::string& path) {
  const std::filesystem::path p(path);
  return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

// Makes the entries of a directory (a rename, a new file) durable.
void sync_directory(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) fail(dir, "cannot open the directory to sync it", errno);
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  // Some file systems cannot sync a directory (EINVAL); the rename itself has happened.
  if (rc != 0 && err != EINVAL) fail(dir, "cannot sync the directory", err);
}
}  // namespace

void replace_file(const std::string& requested, std::string_view contents) {
  // Through a symbolic link: replace the file it names, not the link.
  struct stat link {};
  std::string path = requested;
  if (::lstat(requested.c_str(), &link) == 0 && S_ISLNK(link.st_mode)) {
    std::error_code ec;
    path = std::filesystem::weakly_canonical(requested, ec).string();
    if (ec) fail(requested, "cannot resolve the link", ec.value());
  }
  // A device or a pipe cannot be replaced (and must never be renamed over): write into it.
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    if (S_ISDIR(st.st_mode)) fail(path, "cannot write", EISDIR);
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) fail(path, "cannot open for writing", errno);
    try {
      write_all(fd, contents, path);
    } catch (...) {
      ::close(fd);
      throw;
    }
    if (::close(fd) != 0) fail(path, "cannot close", errno);
    return;
  }
  // The temporary is this process's own: two processes replacing one file (the ranks of
  // a sweep writing its table) each rename a whole file, the last one wins.
  const std::string tmp = path + ".tmp." + std::to_string(long(::getpid()));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(tmp, "cannot create", errno);
  try {
    write_all(fd, contents, tmp);
    if (::fsync(fd) != 0) fail(tmp, "cannot sync", errno);
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(tmp, "cannot close", err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(path, "cannot replace", err);
  }
  sync_directory(parent_of(path));
}

AppendFile::AppendFile(const std::string& path, bool truncate) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC | (truncate ? O_TRUNC : 0), 0644);
  if (fd_ < 0) fail(path, "cannot open for writing", errno);
}

AppendFile::AppendFile(AppendFile&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), path_(std::move(other.path_)) {}

AppendFile& AppendFile::operator=(AppendFile&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    path_ = std::move(other.path_);
  }
  return *this;
}

AppendFile::~AppendFile() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendFile::write(std::string_view data) {
  if (fd_ < 0) throw OutputError(path_ + ": write to a file that is not open");
  write_all(fd_, data, path_);
}

void AppendFile::sync() {
  if (fd_ < 0) return;
  // Character devices and pipes cannot be synced (EINVAL); what was written has gone.
  if (::fsync(fd_) != 0 && errno != EINVAL) fail(path_, "cannot sync", errno);
}

}  // namespace rheodem
