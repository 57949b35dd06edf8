#pragma once
#include <stdexcept>
#include <string>

namespace ts::formats {

/// A file that cannot be used. what() is one line: "<file>: <where>: <reason>", where <where>
/// is a JSON path ("$.path.segments[2].duration_s"), a CSV "line N", or a parse offset
/// ("line L, column C").
class FormatError : public std::runtime_error {
 public:
  FormatError(std::string file, std::string where, std::string reason)
      : std::runtime_error(compose(file, where, reason)),
        file_(std::move(file)),
        where_(std::move(where)),
        reason_(std::move(reason)) {}
  const std::string& file() const { return file_; }
  const std::string& where() const { return where_; }
  const std::string& reason() const { return reason_; }

 private:
  static std::string compose(const std::string& f, const std::string& w, const std::string& r) {
    std::string s = f;
    if (!w.empty()) s += (s.empty() ? "" : ": ") + w;
    return s + (s.empty() ? "" : ": ") + r;
  }
  std::string file_, where_, reason_;
};

}  // namespace ts::formats
