#include "handarm/io/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <utility>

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
  Descriptor(Descriptor&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  ~Descriptor() {
    if (fd_ >= 0) close(fd_);
  }
  Descriptor(const Descriptor&) = delete;
  Descriptor& operator=(const Descriptor&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

FileReadError cannotOpen(const std::string& path, const std::string& what, const char* verb) {
  return FileReadError(FileReadError::Kind::kCannotOpen,
                       path + ": cannot " + verb + " " + what + " (" + std::strerror(errno) + ")");
}

FileReadError notRegular(const std::string& path, const std::string& what, mode_t mode) {
  return FileReadError(FileReadError::Kind::kNotRegular,
                       path + ": cannot open " + what + ": not a regular file (" + kindOf(mode) + ")");
}

// `path` opened for reading, a regular file (`flags` added to open's), with its status. Throws FileReadError.
Descriptor openRegularFile(const std::string& path, const std::string& what, int flags, struct stat& status) {
  // O_NONBLOCK: opening a FIFO returns at once instead of waiting for a writer; fstat then refuses it.
  const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | flags);
  if (fd < 0) throw cannotOpen(path, what, "open");
  Descriptor file(fd);
  if (fstat(fd, &status) != 0) throw cannotOpen(path, what, "open");
  if (!S_ISREG(status.st_mode)) throw notRegular(path, what, status.st_mode);
  return file;
}

// The open regular file from byte `offset` to its end, the whole file at most `max_bytes`.
std::string readFrom(const Descriptor& file, const struct stat& status, const std::string& path,
                     const std::string& what, std::size_t max_bytes, std::size_t offset) {
  const auto too_large = [&] {
    return FileReadError(FileReadError::Kind::kTooLarge,
                         path + ": " + what + " holds more than " + std::to_string(max_bytes) + " bytes");
  };
  const auto size = static_cast<std::uintmax_t>(status.st_size);
  if (size > max_bytes) throw too_large();
  if (lseek(file.get(), static_cast<off_t>(offset), SEEK_SET) < 0) throw cannotOpen(path, what, "read");
  // Read to the end (at most one byte past the limit): the file may grow while it is read. The buffer starts
  // at the file's size, not the limit, so a small file does not pay for clearing the limit's bytes.
  const std::size_t limit = offset <= max_bytes ? max_bytes - offset + 1 : 1;
  const std::size_t expected = offset < size ? static_cast<std::size_t>(size - offset) : 0;
  std::string contents(std::min<std::size_t>(expected + 1, limit), '\0');
  std::size_t got_bytes = 0;
  while (got_bytes < limit) {
    if (got_bytes == contents.size()) contents.resize(std::min(limit, 2 * contents.size()));
    const ssize_t got = read(file.get(), contents.data() + got_bytes, contents.size() - got_bytes);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw cannotOpen(path, what, "read");
    if (got == 0) break;
    got_bytes += static_cast<std::size_t>(got);
  }
  if (got_bytes + offset > max_bytes) throw too_large();
  contents.resize(got_bytes);
  return contents;
}

constexpr const char* kRunFile = "the run's file";

}  // namespace

bool FileWriteError::diskFull() const { return system_error_ == ENOSPC || system_error_ == EDQUOT; }

std::string readRegularFile(const std::string& path, const std::string& what, std::size_t max_bytes) {
  struct stat status {};
  const Descriptor file = openRegularFile(path, what, 0, status);
  return readFrom(file, status, path, what, max_bytes, 0);
}

std::optional<std::string> runFilePath(const std::string& folder, const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path path = fs::path(folder) / name;
  std::error_code error;
  const auto cannot_open = [&] {
    return FileReadError(FileReadError::Kind::kCannotOpen,
                         path.string() + ": cannot open " + kRunFile + " (" + error.message() + ")");
  };
  if (fs::symlink_status(path, error).type() == fs::file_type::not_found) return std::nullopt;
  if (error) throw cannot_open();
  const auto resolve = [&](const fs::path& given) {
    const fs::path resolved = fs::canonical(given, error);  // a link to nothing: "No such file or directory"
    if (error) throw cannot_open();
    return resolved;
  };
  const fs::path resolved_folder = resolve(folder);
  const fs::path resolved = resolve(path);
  if (std::mismatch(resolved_folder.begin(), resolved_folder.end(), resolved.begin(), resolved.end()).first !=
      resolved_folder.end()) {
    throw FileReadError(
        FileReadError::Kind::kOutsideFolder,
        path.string() + ": cannot open " + kRunFile + ": a link out of the run folder (to " + resolved.string() + ")");
  }
  struct stat status {};
  if (stat(resolved.c_str(), &status) != 0) throw cannotOpen(path.string(), kRunFile, "open");
  if (!S_ISREG(status.st_mode)) throw notRegular(path.string(), kRunFile, status.st_mode);
  return resolved.string();
}

std::optional<std::string> readRunFile(const std::string& folder, const std::string& name, std::size_t max_bytes,
                                       std::size_t offset) {
  const std::optional<std::string> resolved = runFilePath(folder, name);
  if (!resolved) return std::nullopt;
  const std::string path = (std::filesystem::path(folder) / name).string();
  struct stat status {};
  // O_NOFOLLOW: the path resolved and checked above must not have become a link since.
  const Descriptor file = openRegularFile(*resolved, kRunFile, O_NOFOLLOW, status);
  return readFrom(file, status, path, kRunFile, max_bytes, offset);
}

void writeFileWhole(const std::string& path, std::string_view contents) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const auto failure = [&](int error) {
    return FileWriteError("cannot write " + path + ": " + std::strerror(error), error);
  };
  // A name of its own for every writer: this process's id and a count (a sweep's processes, the view's thread).
  static std::atomic<unsigned> written_files{0};
  std::string temporary;
  int fd = -1;
  do {
    temporary = (target.parent_path() / ("." + target.filename().string() + "." + std::to_string(getpid()) + "-" +
                                         std::to_string(written_files++) + ".tmp"))
                    .string();
    fd = open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  } while (fd < 0 && errno == EEXIST);
  if (fd < 0) throw failure(errno);
  const Descriptor file(fd);
  const auto discard = [&](int error) {
    unlink(temporary.c_str());
    return failure(error);
  };
  for (std::size_t done = 0; done < contents.size();) {
    const ssize_t wrote = write(fd, contents.data() + done, contents.size() - done);
    if (wrote < 0 && errno == EINTR) continue;
    if (wrote < 0) throw discard(errno);
    done += static_cast<std::size_t>(wrote);
  }
  // Synced before the rename: else a crash could leave the new name on a file whose data never reached the disk.
  if (fsync(fd) != 0) throw discard(errno);
  if (rename(temporary.c_str(), path.c_str()) != 0) throw discard(errno);
  // The rename itself on the disk, as far as the folder lets us (best effort: the file is whole either way).
  const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  const int folder_fd = open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (folder_fd >= 0) {
    fsync(folder_fd);
    close(folder_fd);
  }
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
