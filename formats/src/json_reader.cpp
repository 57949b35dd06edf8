#include "trackstation/formats/json_reader.hpp"

#include <QFile>
#include <QJsonParseError>

#include <charconv>
#include <cmath>
#include <limits>

#include "trackstation/core/angles.hpp"

namespace ts::formats::detail {

namespace {

QString qkey(std::string_view key) {
  return QString::fromUtf8(key.data(), static_cast<qsizetype>(key.size()));
}

std::string join(std::initializer_list<std::string_view> items) {
  std::string out;
  for (std::string_view item : items) {
    if (!out.empty()) out += ", ";
    out += item;
  }
  return out;
}

}  // namespace

std::string number_text(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string line_column(const QByteArray& text, qsizetype offset) {
  if (offset < 0) offset = 0;
  if (offset > text.size()) offset = text.size();
  long long line = 1;
  long long column = 1;
  for (qsizetype i = 0; i < offset; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      ++line;
      column = 1;
    } else if ((c & 0xC0) != 0x80) {  // count UTF-8 characters, not continuation bytes
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

QByteArray read_file_bytes(const std::string& path) {
  QFile file(QString::fromStdString(path));
  if (!file.exists()) throw FormatError(path, "", "cannot open file: no such file");
  if (!file.open(QIODevice::ReadOnly)) {
    throw FormatError(path, "", "cannot open file: " + file.errorString().toStdString());
  }
  QByteArray bytes = file.readAll();
  if (file.error() != QFileDevice::NoError) {
    throw FormatError(path, "", "cannot read file: " + file.errorString().toStdString());
  }
  return bytes;
}

std::string type_name(const QJsonValue& value) {
  switch (value.type()) {
    case QJsonValue::Null:
      return "null";
    case QJsonValue::Bool:
      return "a boolean";
    case QJsonValue::Double:
      return "a number";
    case QJsonValue::String:
      return "a string";
    case QJsonValue::Array:
      return "an array";
    case QJsonValue::Object:
      return "an object";
    case QJsonValue::Undefined:
      return "nothing";
  }
  return "an unknown value";
}

QJsonObject parse_json_object(const QByteArray& text, const std::string& file) {
  QJsonParseError error{};
  const QJsonDocument document = QJsonDocument::fromJson(text, &error);
  if (error.error != QJsonParseError::NoError) {
    throw FormatError(file, line_column(text, error.offset),
                      "not valid JSON: " + error.errorString().toStdString());
  }
  if (!document.isObject()) {
    throw FormatError(file, "$",
                      std::string("the top level must be a JSON object, got ") +
                          (document.isArray() ? "an array" : "something else"));
  }
  return document.object();
}

// ---------------------------------------------------------------------------------------------

std::string JsonObject::path_of(std::string_view key) const {
  return path_ + "." + std::string(key);
}

bool JsonObject::has(std::string_view key) const {
  return object_.contains(qkey(key));
}

void JsonObject::fail(std::string_view key, const std::string& reason) const {
  throw FormatError(*file_, path_of(key), reason);
}

void JsonObject::fail_here(const std::string& reason) const {
  throw FormatError(*file_, path_, reason);
}

void JsonObject::allow_only(std::initializer_list<std::string_view> accepted) const {
  for (auto it = object_.begin(); it != object_.end(); ++it) {
    const std::string key = it.key().toStdString();
    bool known = false;
    for (std::string_view a : accepted) known = known || key == a;
    if (!known) fail(key, "unknown field '" + key + "' (accepted: " + join(accepted) + ")");
  }
}

QJsonValue JsonObject::value(std::string_view key) const {
  return object_.value(qkey(key));
}

QJsonValue JsonObject::require(std::string_view key) const {
  if (!has(key)) fail(key, "missing required field '" + std::string(key) + "'");
  return value(key);
}

double JsonObject::as_number(std::string_view key, const QJsonValue& v) const {
  if (!v.isDouble()) fail(key, "expected a number, got " + type_name(v));
  const double d = v.toDouble();
  if (!std::isfinite(d)) fail(key, "must be a finite number (got " + number_text(d) + ")");
  return d;
}

double JsonObject::number(std::string_view key) const {
  return as_number(key, require(key));
}

std::optional<double> JsonObject::optional_number(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return as_number(key, value(key));
}

std::optional<long long> JsonObject::optional_integer(std::string_view key, long long min,
                                                      long long max) const {
  const std::optional<double> d = optional_number(key);
  if (!d) return std::nullopt;
  if (std::floor(*d) != *d) fail(key, "expected a whole number, got " + number_text(*d));
  if (*d < static_cast<double>(min) || *d > static_cast<double>(max)) {
    fail(key, "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "] (got " +
                  number_text(*d) + ")");
  }
  return static_cast<long long>(*d);
}

long long JsonObject::integer(std::string_view key, long long min, long long max) const {
  require(key);
  return *optional_integer(key, min, max);
}

double JsonObject::positive(std::string_view key, double value) const {
  if (!(value > 0.0)) fail(key, "must be > 0 (got " + number_text(value) + ")");
  return value;
}

double JsonObject::non_negative(std::string_view key, double value) const {
  if (!(value >= 0.0)) fail(key, "must be >= 0 (got " + number_text(value) + ")");
  return value;
}

double JsonObject::nonzero(std::string_view key, double value) const {
  if (value == 0.0) fail(key, "must not be zero");
  return value;
}

double JsonObject::fraction(std::string_view key, double value) const {
  if (!(value >= 0.0 && value < 1.0)) fail(key, "must be in [0, 1) (got " + number_text(value) + ")");
  return value;
}

std::optional<std::string> JsonObject::optional_string(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  const QJsonValue v = value(key);
  if (!v.isString()) fail(key, "expected a string, got " + type_name(v));
  return v.toString().toStdString();
}

std::string JsonObject::string(std::string_view key) const {
  require(key);
  return *optional_string(key);
}

std::string JsonObject::choice(std::string_view key, std::initializer_list<std::string_view> accepted,
                               std::string_view what) const {
  const std::string s = string(key);
  for (std::string_view a : accepted) {
    if (s == a) return s;
  }
  fail(key, "unknown " + std::string(what) + " '" + s + "' (accepted: " + join(accepted) + ")");
}

std::optional<JsonObject> JsonObject::optional_object(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  const QJsonValue v = value(key);
  if (!v.isObject()) fail(key, "expected an object, got " + type_name(v));
  return JsonObject(v.toObject(), path_of(key), file_);
}

JsonObject JsonObject::object(std::string_view key) const {
  require(key);
  return *optional_object(key);
}

JsonArray JsonObject::array(std::string_view key) const {
  const QJsonValue v = require(key);
  if (!v.isArray()) fail(key, "expected an array, got " + type_name(v));
  return JsonArray(v.toArray(), path_of(key), file_);
}

std::string_view JsonObject::one_of(std::string_view a, std::string_view b, bool required) const {
  const bool has_a = has(a);
  const bool has_b = has(b);
  if (has_a && has_b) {
    fail(b, "give either '" + std::string(a) + "' or '" + std::string(b) + "', not both");
  }
  if (!has_a && !has_b) {
    if (required) {
      fail_here("missing required field: give '" + std::string(a) + "' or '" + std::string(b) + "'");
    }
    return {};
  }
  return has_a ? a : b;
}

std::optional<double> JsonObject::angle(std::string_view base, bool required) const {
  const std::string rad = std::string(base) + "_rad";
  const std::string deg = std::string(base) + "_deg";
  const std::string_view which = one_of(rad, deg, required);
  if (which.empty()) return std::nullopt;
  const double value = number(which);
  return which == rad ? value : core::deg_to_rad(value);
}

// ---------------------------------------------------------------------------------------------

std::string JsonArray::path_of(qsizetype index) const {
  return path_ + "[" + std::to_string(index) + "]";
}

void JsonArray::fail_here(const std::string& reason) const {
  throw FormatError(*file_, path_, reason);
}

JsonObject JsonArray::object_at(qsizetype index) const {
  const QJsonValue v = array_.at(index);
  if (!v.isObject()) throw FormatError(*file_, path_of(index), "expected an object, got " + type_name(v));
  return JsonObject(v.toObject(), path_of(index), file_);
}

// ---------------------------------------------------------------------------------------------

void check_format_and_version(const JsonObject& root, std::string_view format, int version,
                              std::string_view what) {
  const std::string f = root.string("format");
  if (f != format) {
    root.fail("format", "not a " + std::string(what) + " file: format is '" + f + "', expected '" +
                            std::string(format) + "'");
  }
  if (!root.has("version")) root.fail("version", "missing required field 'version'");
  const double v = root.number("version");
  if (v != static_cast<double>(version)) {
    root.fail("version", "unsupported version " + number_text(v) + " (this build reads " +
                             std::to_string(version) + ")");
  }
}

}  // namespace ts::formats::detail
