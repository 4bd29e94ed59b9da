#include "io/run_directory.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace rheodem {

namespace fs = std::filesystem;

namespace {
constexpr const char* kLockName = ".lock";
// What `rheodem run` writes into its directory (and the folders of `plot` and `render`).
// config.toml is not among them: it holds no result, and the configuration a user keeps
// in the directory is read before it is replaced by the resolved one. The temporaries of
// atomic replacement (NAME.tmp.PID, io/output_file.hpp) a killed run leaves, of these
// and of config.toml, count as results too.
constexpr const char* kResults[] = {"timeseries.csv", "summary.json", "checkpoint.bin", "failure.chk",
                                    "trajectory.lammpstrj", "plots", "render"};

long read_pid(const std::string& lock_path) {
  std::ifstream in(lock_path);
  long pid = 0;
  in >> pid;
  return in ? pid : 0;
}
}  // namespace

DirectoryLock::DirectoryLock(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw RunDirectoryError(dir + ": cannot create the output directory: " + ec.message());
  const std::string path = (fs::path(dir) / kLockName).string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw RunDirectoryError(path + ": cannot open the directory's lock: " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) {
      const long pid = read_pid(path);
      throw RunDirectoryError(dir + ": another rheodem process" + (pid > 0 ? " (pid " + std::to_string(pid) + ")" : std::string()) +
                              " is running in this directory; wait for it, stop it, or choose another output.dir");
    }
    throw RunDirectoryError(path + ": cannot lock the directory: " + std::strerror(err));
  }
  const std::string pid = std::to_string(long(::getpid())) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != ssize_t(pid.size()))
    throw RunDirectoryError(path + ": cannot write the directory's lock: " + std::strerror(errno));
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the lock
}

long directory_holder(const std::string& dir) {
  const std::string path = (fs::path(dir) / kLockName).string();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  long holder = 0;
  if (::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK) holder = std::max(1L, read_pid(path));
  ::close(fd);  // (releases the shared lock if it was taken)
  return holder;
}

std::vector<std::string> run_results(const std::string& dir) {
  std::vector<std::string> found;
  std::error_code ec;
  for (const char* name : kResults)
    if (fs::exists(fs::path(dir) / name, ec)) found.push_back(name);
  auto temporary = [](const std::string& file) {
    if (file.rfind("config.toml.tmp.", 0) == 0) return true;
    for (const char* name : kResults)
      if (file.rfind(std::string(name) + ".tmp.", 0) == 0) return true;
    return false;
  };
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (temporary(entry.path().filename().string())) found.push_back(entry.path().filename().string());
  return found;
}

void remove_run_results(const std::string& dir) {
  for (const std::string& name : run_results(dir)) {
    std::error_code ec;
    fs::remove_all(fs::path(dir) / name, ec);
    if (ec) throw RunDirectoryError((fs::path(dir) / name).string() + ": cannot remove it: " + ec.message());
  }
}

}  // namespace rheodem
