#pragma once
// A small deterministic JSON writer: the same calls give the same bytes (metrics files, profiles).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ts::formats {

/// The shortest text that reads back to the same double ("0.1", "80", "1e-05"); locale independent.
std::string format_shortest(double value);

/// A JSON document written in the order it is given, two-space indented, numbers in their
/// shortest round-trip form, non-finite numbers as null. Same calls => same bytes.
class JsonWriter {
 public:
  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  JsonWriter& key(std::string_view name);
  JsonWriter& value(double number);
  JsonWriter& value(std::int64_t number);
  JsonWriter& value(std::uint64_t number);
  JsonWriter& value(int number) { return value(static_cast<std::int64_t>(number)); }
  JsonWriter& value(std::string_view text);
  JsonWriter& value(const char* text) { return value(std::string_view(text)); }
  JsonWriter& value(bool flag);
  JsonWriter& null();
  JsonWriter& optional(const std::optional<double>& number) { return number ? value(*number) : null(); }
  /// The document, ending with a newline.
  std::string str() const { return out_ + "\n"; }

 private:
  void before_value();
  void newline();
  std::string out_;
  std::vector<int> counts_;  // values written so far in each open container
  bool after_key_{false};
};

/// A JSON string literal, quotes included.
std::string json_escape(std::string_view text);

}  // namespace ts::formats
