#pragma once
// The reader helper of the trajectory, profile and controller files: a view of one JSON object that
// knows its JSON path ("$.path.segments[2]") and the file it came from, with typed getters that
// throw FormatError(file, "<path>.<key>", reason) on the first problem.
//
// Every getter checks the type, and numbers are always checked to be finite. Range checks
// (positive, non-negative, in [0, 1), ...) are separate one-liners on the returned value so the
// error names the field. Call allow_only() with the accepted keys to reject typos.

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QJsonValue>

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "trackstation/formats/errors.hpp"

namespace ts::formats::detail {

/// Formats a number for messages ("0.1", "-3", "inf").
std::string number_text(double value);

/// "line L, column C" (1-based; column counts UTF-8 characters) for a byte offset into text.
std::string line_column(const QByteArray& text, qsizetype offset);

/// Reads a whole file. Throws FormatError(path, "", "cannot open file: ...").
QByteArray read_file_bytes(const std::string& path);

/// Parses JSON text that must be an object. Throws FormatError with "line L, column C" on a
/// syntax error and "$" when the top level is not an object.
QJsonObject parse_json_object(const QByteArray& text, const std::string& file);

class JsonArray;

class JsonObject {
 public:
  JsonObject(QJsonObject object, std::string path, const std::string* file)
      : object_(std::move(object)), path_(std::move(path)), file_(file) {}

  const std::string& path() const { return path_; }
  const std::string& file() const { return *file_; }
  /// "<path>.<key>"
  std::string path_of(std::string_view key) const;
  bool has(std::string_view key) const;

  [[noreturn]] void fail(std::string_view key, const std::string& reason) const;  // at path_of(key)
  [[noreturn]] void fail_here(const std::string& reason) const;                   // at path()

  /// Rejects any key not in `accepted`: "unknown field 'durtion_s' (accepted: a, b, c)".
  void allow_only(std::initializer_list<std::string_view> accepted) const;

  // Numbers (always finite).
  double number(std::string_view key) const;
  std::optional<double> optional_number(std::string_view key) const;
  double number_or(std::string_view key, double fallback) const {
    return optional_number(key).value_or(fallback);
  }
  /// A whole number in [min, max].
  long long integer(std::string_view key, long long min, long long max) const;
  std::optional<long long> optional_integer(std::string_view key, long long min, long long max) const;

  // Range checks on a value read from `key` (the error names the key).
  double positive(std::string_view key, double value) const;      // > 0
  double non_negative(std::string_view key, double value) const;  // >= 0
  double nonzero(std::string_view key, double value) const;       // != 0
  double fraction(std::string_view key, double value) const;      // in [0, 1)

  // Strings.
  std::string string(std::string_view key) const;
  std::optional<std::string> optional_string(std::string_view key) const;
  /// One of `accepted`; "unknown <what> 'x' (accepted: a, b)".
  std::string choice(std::string_view key, std::initializer_list<std::string_view> accepted,
                     std::string_view what) const;

  // Nested values.
  JsonObject object(std::string_view key) const;
  std::optional<JsonObject> optional_object(std::string_view key) const;
  JsonArray array(std::string_view key) const;

  /// Two alternative keys: exactly one must be present (required) or at most one (!required).
  /// Returns the key that is present, or an empty view when neither is.
  std::string_view one_of(std::string_view a, std::string_view b, bool required) const;
  /// An angle given as <base>_rad or <base>_deg (exactly one when required, at most one
  /// otherwise), in radians.
  std::optional<double> angle(std::string_view base, bool required) const;

 private:
  QJsonValue value(std::string_view key) const;
  QJsonValue require(std::string_view key) const;
  double as_number(std::string_view key, const QJsonValue& v) const;

  QJsonObject object_;
  std::string path_;
  const std::string* file_;
};

class JsonArray {
 public:
  JsonArray(QJsonArray array, std::string path, const std::string* file)
      : array_(std::move(array)), path_(std::move(path)), file_(file) {}
  const std::string& path() const { return path_; }
  qsizetype size() const { return array_.size(); }
  bool empty() const { return array_.isEmpty(); }
  std::string path_of(qsizetype index) const;
  [[noreturn]] void fail_here(const std::string& reason) const;
  /// The element at `index`, which must be an object.
  JsonObject object_at(qsizetype index) const;

 private:
  QJsonArray array_;
  std::string path_;
  const std::string* file_;
};

/// The name of a JSON value's type for messages ("a string", "an array", ...).
std::string type_name(const QJsonValue& value);

/// Checks "format" and "version" of a top-level object.
void check_format_and_version(const JsonObject& root, std::string_view format, int version,
                              std::string_view what);

}  // namespace ts::formats::detail
