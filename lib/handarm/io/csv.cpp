#include "handarm/io/csv.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>

namespace handarm::io {

FileLineSink::FileLineSink(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw IoError("cannot create '" + path + "': " + std::strerror(errno));
}

FileLineSink::~FileLineSink() {
  if (fd_ >= 0) ::close(fd_);
}

void FileLineSink::writeLine(std::string_view line) {
  const size_t length = line.size();
  while (!line.empty()) {
    const ssize_t written = ::write(fd_, line.data(), line.size());
    if (written < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      // A full disk may have taken part of the line: cut it off, so that the file ends in a whole row.
      if (ftruncate(fd_, static_cast<off_t>(complete_bytes_)) == 0) lseek(fd_, 0, SEEK_END);
      throw IoError("cannot write to '" + path_ + "': " + std::strerror(error));
    }
    line.remove_prefix(static_cast<size_t>(written));
  }
  complete_bytes_ += length;
}

namespace {

void appendDouble(std::string& out, double value) {
  if (std::isnan(value)) {
    out += "nan";
  } else if (std::isinf(value)) {
    out += value > 0 ? "inf" : "-inf";
  } else {
    char buffer[32];  // the longest shortest-round-trip double is 24 characters
    const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof buffer, value);
    out.append(buffer, static_cast<size_t>(result.ptr - buffer));  // (first, last) would go through _M_replace
  }
}

}  // namespace

std::string formatDouble(double value) {
  std::string text;
  appendDouble(text, value);
  return text;
}

void CsvLine::separate() {
  if (fields_++ > 0) text_ += ',';
}

void CsvLine::addNumber(double value) {
  separate();
  appendDouble(text_, value);
}

void CsvLine::addInteger(int64_t value) {
  separate();
  char buffer[24];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof buffer, value);
  text_.append(buffer, static_cast<size_t>(result.ptr - buffer));
}

void appendCsvText(std::string& line, std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) {
    line += text;
    return;
  }
  line += '"';
  for (const char c : text) {
    if (c == '"') line += '"';
    line += c;
  }
  line += '"';
}

void CsvLine::addText(std::string_view text) {
  separate();
  appendCsvText(text_, text);
}

std::string_view CsvLine::finish() {
  text_ += '\n';
  return text_;
}

void CsvLine::clear() {
  text_.clear();
  fields_ = 0;
}

}  // namespace handarm::io
