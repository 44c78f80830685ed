#include "handarm/runtime/output_folder.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>

#include "handarm/io/files.hpp"

namespace handarm::runtime {
namespace {

namespace fs = std::filesystem;

constexpr const char* kLockName = ".lock";
constexpr const char* kPreviousName = ".previous";

io::IoError folderError(const fs::path& folder, const std::string& what) {
  return io::IoError("output folder '" + folder.string() + "': " + what);
}

// The folder's state table holds a row (a tick of the run that wrote it). Only a regular file inside the folder
// is read (io::runFilePath; a FIFO would block, a link to /dev/zero never end), and only up to its second line:
// io::readRunFile would read a long run's whole table. Throws io::FileReadError naming the file otherwise.
bool stateTableHasARow(const fs::path& folder) {
  const std::optional<std::string> path = io::runFilePath(folder.string(), "state.csv");
  if (!path) return false;
  std::ifstream table(*path);
  std::string line;
  return std::getline(table, line) && std::getline(table, line);
}

// Moves the run's files that are in `from` to `to` (replacing what `to` holds under their names).
void moveRunFiles(const fs::path& from, const fs::path& to) {
  for (const std::string& name : runFileNames()) {
    std::error_code error;
    if (!fs::exists(fs::symlink_status(from / name))) continue;
    fs::rename(from / name, to / name, error);
    if (error) throw folderError(from, "cannot move " + name + ": " + error.message());
  }
}

void removeRunFiles(const fs::path& folder) {
  for (const std::string& name : runFileNames()) {
    std::error_code error;
    fs::remove(folder / name, error);
    if (error) throw folderError(folder, "cannot remove " + name + ": " + error.message());
  }
}

}  // namespace

OutputFolder::OutputFolder(const RunPlan& plan) : folder_(plan.output) {
  std::error_code error;
  fs::create_directories(folder_, error);
  if (error) throw folderError(folder_, error.message());
  const std::string lock_path = (folder_ / kLockName).string();
  lock_fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) throw folderError(folder_, lock_path + ": " + std::strerror(errno));
  if (flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    const int lock_error = errno;
    std::string holder(256, '\0');
    const ssize_t got = ::pread(lock_fd_, holder.data(), holder.size(), 0);
    holder.resize(got > 0 ? static_cast<size_t>(got) : 0);
    while (!holder.empty() && holder.back() == '\n') holder.pop_back();
    ::close(lock_fd_);
    lock_fd_ = -1;
    if (lock_error != EWOULDBLOCK) {
      throw folderError(folder_, "cannot lock " + lock_path + ": " + std::strerror(lock_error));
    }
    throw std::invalid_argument("output folder '" + plan.output + "' is in use by " +
                                (holder.empty() ? std::string("another run") : holder) +
                                ": give another --output, or wait for that run to end");
  }
  const std::string holder = "run " + plan.run_id + " (pid " + std::to_string(getpid()) + ")\n";
  const auto written = ftruncate(lock_fd_, 0) == 0 ? ::pwrite(lock_fd_, holder.data(), holder.size(), 0) : -1;
  if (written != static_cast<ssize_t>(holder.size())) {
    throw folderError(folder_, "cannot write " + lock_path + ": " + std::strerror(errno));
  }
  // A launcher that died during its run left the previous run's files aside: its own stay if it ticked.
  if (fs::exists(folder_ / kPreviousName)) finish(stateTableHasARow(folder_));
  fs::create_directory(folder_ / kPreviousName, error);
  if (error) throw folderError(folder_, error.message());
  moveRunFiles(folder_, folder_ / kPreviousName);
  try {
    io::writeFileWhole((folder_ / "run.env").string(), "LCM_DEFAULT_URL=" + plan.url + "\nHANDARM_RUN_ID=" +
                                                           plan.run_id + "\nHANDARM_PREFIX=" + plan.prefix + '\n');
    io::writeFileWhole(runConfigPath(plan), plan.config_text);
  } catch (const io::FileWriteError& e) {
    throw folderError(folder_, e.what());
  }
}

OutputFolder::~OutputFolder() {
  if (lock_fd_ < 0) return;
  const int ignored = ftruncate(lock_fd_, 0);  // the holder's name goes with its hold (the next one writes its own)
  (void)ignored;
  ::close(lock_fd_);
}

bool OutputFolder::ticked(const node::RunSummary& summary) const {
  return summary.lastTickSeen() >= 0 || stateTableHasARow(folder_);
}

void OutputFolder::finish(bool keep_this_run) {
  const fs::path previous = folder_ / kPreviousName;
  if (!keep_this_run) {
    removeRunFiles(folder_);
    moveRunFiles(previous, folder_);
  }
  std::error_code error;
  fs::remove_all(previous, error);
  if (error) throw folderError(folder_, "cannot remove " + previous.string() + ": " + error.message());
}

}  // namespace handarm::runtime
