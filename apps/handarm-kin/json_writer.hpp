// A minimal JSON writer for handarm-kin's one-object-per-line output: shortest round-trip numbers,
// null for non-finite values (JSON has no inf or NaN).
#pragma once

#include <charconv>
#include <cmath>
#include <string>

#include <Eigen/Core>

namespace handarm::apps {

class JsonWriter {
 public:
  JsonWriter& beginObject() { return open('{'); }
  JsonWriter& endObject() { return close('}'); }
  JsonWriter& beginArray() { return open('['); }
  JsonWriter& endArray() { return close(']'); }

  JsonWriter& key(const std::string& name) {
    separate();
    writeString(name);
    out_ += ": ";
    after_key_ = true;
    return *this;
  }
  JsonWriter& value(double number) {
    separate();
    if (!std::isfinite(number)) {
      out_ += "null";
      return *this;
    }
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, number);
    out_.append(buffer, result.ptr);
    return *this;
  }
  JsonWriter& value(int number) {
    separate();
    out_ += std::to_string(number);
    return *this;
  }
  JsonWriter& value(const std::string& text) {
    separate();
    writeString(text);
    return *this;
  }
  JsonWriter& value(const char* text) { return value(std::string(text)); }
  template <typename Derived>
  JsonWriter& vector(const Eigen::DenseBase<Derived>& v) {
    beginArray();
    for (Eigen::Index i = 0; i < v.size(); ++i) value(static_cast<double>(v(i)));
    return endArray();
  }
  template <typename Derived>
  JsonWriter& matrix(const Eigen::DenseBase<Derived>& m) {
    beginArray();
    for (Eigen::Index r = 0; r < m.rows(); ++r) vector(m.row(r));
    return endArray();
  }
  const std::string& str() const { return out_; }

 private:
  JsonWriter& open(char bracket) {
    separate();
    out_ += bracket;
    first_ = true;
    return *this;
  }
  JsonWriter& close(char bracket) {
    out_ += bracket;
    first_ = false;
    return *this;
  }
  void separate() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (!first_) out_ += ", ";
    first_ = false;
  }
  void writeString(const std::string& text) {
    out_ += '"';
    for (const char c : text) {
      if (c == '"' || c == '\\') {
        out_ += '\\';
        out_ += c;
      } else if (static_cast<unsigned char>(c) < 0x20) {
        char escaped[8];
        std::snprintf(escaped, sizeof escaped, "\\u%04x", c);
        out_ += escaped;
      } else {
        out_ += c;
      }
    }
    out_ += '"';
  }

  std::string out_;
  bool first_ = true;
  bool after_key_ = false;
};

}  // namespace handarm::apps
