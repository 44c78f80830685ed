// The files of a run: an input (a config, a robot, a URDF) read whole, refusing anything that is not a
// regular file (a FIFO would block the reader until a writer comes, a device such as /dev/zero never
// ends); a run folder's files read only where they are the run's own; the files a run writes once
// (run.json, summary.txt, view.html) written whole or not at all; and the places an output folder must not be.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "handarm/io/csv.hpp"

namespace handarm::io {

class FileReadError : public IoError {
 public:
  enum class Kind { kCannotOpen, kNotRegular, kTooLarge, kOutsideFolder };
  FileReadError(Kind kind, const std::string& message) : IoError(message), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

// A file that could not be written, with the system's reason (errno).
class FileWriteError : public IoError {
 public:
  FileWriteError(const std::string& message, int system_error) : IoError(message), system_error_(system_error) {}
  // No room left: the disk, or the user's quota on it, is full.
  bool diskFull() const;

 private:
  int system_error_;
};

// The contents of the regular file `path` (symbolic links followed). Throws FileReadError:
// "PATH: cannot open WHAT (reason)", "PATH: cannot open WHAT: not a regular file (a FIFO)" or
// "PATH: WHAT holds more than MAX bytes". `what` names the file for the user ("the file", "URDF file").
std::string readRegularFile(const std::string& path, const std::string& what, std::size_t max_bytes);

// The file `name` of the run folder `folder`, from byte `offset` to its end, or nullopt when the folder has no
// such file: for every reader of run folders (the view, spy). Only a regular file inside the folder is read,
// once its links are resolved, of at most `max_bytes` bytes; throws FileReadError naming the file and why for
// anything else: "FOLDER/NAME: cannot open the run's file: not a regular file (a FIFO)" (which would block),
// "...: a link out of the run folder (to /etc/shadow)" (a link to /dev/zero would never end),
// "FOLDER/NAME: the run's file holds more than MAX bytes".
std::optional<std::string> readRunFile(const std::string& folder, const std::string& name, std::size_t max_bytes,
                                       std::size_t offset = 0);

// The path of the file `name` of the run folder `folder` with its links resolved, checked as readRunFile checks
// it, or nullopt when there is none: for a reader that takes a path (the config loader).
std::optional<std::string> runFilePath(const std::string& folder, const std::string& name);

// Writes `contents` to `path` whole or not at all: into a temporary file in the same folder, synced to the disk,
// then renamed over `path`, so that a reader finds the old file or the new one and never a part of one (a full
// disk leaves the old file, or none, not an empty one). Throws FileWriteError "cannot write PATH: REASON", and
// leaves no temporary file.
void writeFileWhole(const std::string& path, std::string_view contents);

// Why `folder` (relative to the working directory; symbolic links followed) cannot be an output folder
// ("is the filesystem root: ...", "is under /proc, ...", "exists and is not a folder"), or "" if it can.
std::string outputFolderProblem(const std::string& folder);

}  // namespace handarm::io
