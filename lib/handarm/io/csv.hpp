// CSV output: lines built field by field (numbers printed shortest-round-trip, text quoted per
// RFC 4180) and written to a line sink, one write(2) per line, so that a row is safe in the kernel
// as soon as it is written even if the process dies right after.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace handarm::io {

class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Where finished lines go (the logger's only output).
class LineSink {
 public:
  virtual ~LineSink() = default;
  virtual void writeLine(std::string_view line) = 0;  // `line` ends in '\n'
};

// A file, created or truncated. Throws IoError naming the path and the reason.
class FileLineSink : public LineSink {
 public:
  explicit FileLineSink(const std::string& path);
  ~FileLineSink() override;
  FileLineSink(const FileLineSink&) = delete;
  FileLineSink& operator=(const FileLineSink&) = delete;
  // Each line goes to the kernel before this returns (a killed process loses nothing written). If the
  // write fails (a full disk), the file is cut back to its last whole line and IoError is thrown.
  void writeLine(std::string_view line) override;

 private:
  std::string path_;
  int fd_ = -1;
  size_t complete_bytes_ = 0;  // the file's length up to its last whole line
};

// The shortest decimal that reads back as exactly `value` ("0.1", "1e-300", "-0"); "nan", "inf", "-inf".
std::string formatDouble(double value);

// Appends `text` to `line` as one CSV field: as it is, or quoted (its quotes doubled) when it holds a comma, a
// quote or a line break (RFC 4180).
void appendCsvText(std::string& line, std::string_view text);

// One CSV line, built left to right.
class CsvLine {
 public:
  void addNumber(double value);
  void addInteger(int64_t value);
  void addText(std::string_view text);  // quoted when it holds a comma, a quote or a line break
  int fieldCount() const { return fields_; }
  // Ends the line with '\n' and returns it; valid until clear(), which starts the next line.
  std::string_view finish();
  void clear();

 private:
  void separate();
  std::string text_;
  int fields_ = 0;
};

}  // namespace handarm::io
