#include "handarm/io/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <iterator>

namespace handarm::io {
namespace {

const char* kindOf(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a file";
}

class Descriptor {
 public:
  explicit Descriptor(int fd) : fd_(fd) {}
  ~Descriptor() { close(fd_); }
  Descriptor(const Descriptor&) = delete;
  Descriptor& operator=(const Descriptor&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

}  // namespace

std::string readRegularFile(const std::string& path, const std::string& what, std::size_t max_bytes) {
  using Kind = FileReadError::Kind;
  const auto system_error = [&](const char* verb) {
    return FileReadError(Kind::kCannotOpen, path + ": cannot " + verb + " " + what + " (" + std::strerror(errno) + ")");
  };
  // O_NONBLOCK: opening a FIFO returns at once instead of waiting for a writer; fstat then refuses it.
  const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw system_error("open");
  const Descriptor file(fd);
  struct stat status {};
  if (fstat(fd, &status) != 0) throw system_error("open");
  if (!S_ISREG(status.st_mode)) {
    throw FileReadError(Kind::kNotRegular,
                        path + ": cannot open " + what + ": not a regular file (" + kindOf(status.st_mode) + ")");
  }
  const auto too_large = [&] {
    return FileReadError(Kind::kTooLarge,
                         path + ": " + what + " holds more than " + std::to_string(max_bytes) + " bytes");
  };
  if (static_cast<std::uintmax_t>(status.st_size) > max_bytes) throw too_large();
  // Read to the end (at most one byte past the limit): the file may grow while it is read. The buffer starts
  // at the file's size, not the limit, so a small file does not pay for clearing the limit's bytes.
  const std::size_t limit = max_bytes + 1;
  std::string contents(std::min<std::size_t>(static_cast<std::size_t>(status.st_size) + 1, limit), '\0');
  std::size_t size = 0;
  while (size < limit) {
    if (size == contents.size()) contents.resize(std::min(limit, 2 * contents.size()));
    const ssize_t got = read(fd, contents.data() + size, contents.size() - size);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw system_error("read");
    if (got == 0) break;
    size += static_cast<std::size_t>(got);
  }
  if (size > max_bytes) throw too_large();
  contents.resize(size);
  return contents;
}

std::string outputFolderProblem(const std::string& folder) {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::path absolute = fs::absolute(folder, error);
  const fs::path resolved = error ? absolute : fs::weakly_canonical(absolute, error);  // a link to /proc is /proc
  if (error) return "cannot be resolved (" + error.message() + ")";
  if (resolved == resolved.root_path()) return "is the filesystem root: give a folder of its own";
  const std::string top = std::next(resolved.begin())->string();
  if (top == "proc" || top == "sys" || top == "dev") return "is under /" + top + ", which holds no files of a run";
  if (fs::exists(resolved, error) && !fs::is_directory(resolved, error)) return "exists and is not a folder";
  return "";
}

}  // namespace handarm::io
