// The files of a run: an input (a config, a robot, a URDF) read whole, refusing anything that is not a
// regular file (a FIFO would block the reader until a writer comes, a device such as /dev/zero never
// ends), and the places an output folder must not be.
#pragma once

#include <cstddef>
#include <string>

#include "handarm/io/csv.hpp"

namespace handarm::io {

class FileReadError : public IoError {
 public:
  enum class Kind { kCannotOpen, kNotRegular, kTooLarge };
  FileReadError(Kind kind, const std::string& message) : IoError(message), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

// The contents of the regular file `path` (symbolic links followed). Throws FileReadError:
// "PATH: cannot open WHAT (reason)", "PATH: cannot open WHAT: not a regular file (a FIFO)" or
// "PATH: WHAT holds more than MAX bytes". `what` names the file for the user ("the file", "URDF file").
std::string readRegularFile(const std::string& path, const std::string& what, std::size_t max_bytes);

// Why `folder` (relative to the working directory; symbolic links followed) cannot be an output folder
// ("is the filesystem root: ...", "is under /proc, ...", "exists and is not a folder"), or "" if it can.
std::string outputFolderProblem(const std::string& folder);

}  // namespace handarm::io
