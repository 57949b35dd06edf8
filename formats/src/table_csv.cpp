// The sampled CSV table (docs/file-formats.md, "Sampled CSV").
#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <QFile>

#include "trackstation/core/huge_pages.hpp"
#include "trackstation/formats/json_reader.hpp"
#include "trackstation/formats/trajectory_file.hpp"

namespace ts::formats {

namespace {

constexpr std::string_view kShortHeader = "t,x,y";
constexpr std::string_view kLongHeader = "t,x,y,dx,dy,ddx,ddy";
constexpr std::size_t kMinRows = 3;

bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}

std::string_view trim(std::string_view s) {
  std::size_t first = 0;
  std::size_t last = s.size();
  while (first < last && is_blank(s[first])) ++first;
  while (last > first && is_blank(s[last - 1])) --last;
  return s.substr(first, last - first);
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = line.find(',', begin);
    fields.push_back(
        trim(line.substr(begin, comma == std::string_view::npos ? std::string_view::npos : comma - begin)));
    if (comma == std::string_view::npos) break;
    begin = comma + 1;
  }
  return fields;
}

/// Why a field is not a value: empty, not a number, out of range or not finite.
std::string field_message(std::string_view f, const char* name) {
  const std::string column = std::string("column '") + name + "'";
  if (f.empty()) return column + ": empty value";
  std::string_view digits = f;
  if (digits.front() == '+') digits.remove_prefix(1);
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (ec == std::errc::result_out_of_range) return column + ": '" + std::string(f) + "' is out of range";
  if (ec != std::errc() || ptr != digits.data() + digits.size())
    return column + ": '" + std::string(f) + "' is not a number";
  return column + ": must be a finite number (got '" + std::string(f) + "')";
}

std::string where_line(std::size_t line) {
  return "line " + std::to_string(line);
}

}  // namespace

core::TableCurve parse_table_csv(std::string_view csv_text, const std::string& path) {
  static constexpr const char* kNames[] = {"t", "x", "y", "dx", "dy", "ddx", "ddy"};
  std::string_view text = csv_text;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 byte order mark

  bool have_header = false;
  bool has_derivatives = false;
  std::size_t columns = 0;
  std::vector<core::TableRow> rows;
  std::size_t line_number = 0;
  std::size_t last_data_line = 0;

  // One pass over the text, the fields of a data row parsed in place: no allocation per row.
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t newline = text.find('\n', begin);
    const std::string_view raw =
        text.substr(begin, newline == std::string_view::npos ? std::string_view::npos : newline - begin);
    begin = newline == std::string_view::npos ? text.size() + 1 : newline + 1;
    ++line_number;
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;

    if (!have_header) {
      std::string normalised;
      for (std::string_view f : split_fields(line))
        normalised += (normalised.empty() ? "" : ",") + std::string(f);
      if (normalised == kShortHeader) {
        columns = 3;
      } else if (normalised == kLongHeader) {
        columns = 7;
        has_derivatives = true;
      } else {
        throw FormatError(
            path, where_line(line_number),
            "the header must be 't,x,y' or 't,x,y,dx,dy,ddx,ddy' (got '" + std::string(line) + "')");
      }
      have_header = true;
      // At most one row per remaining line.
      std::size_t remaining_lines = 1;
      for (std::size_t at = text.find('\n', begin); at != std::string_view::npos;
           at = text.find('\n', at + 1))
        ++remaining_lines;
      core::reserve_huge(rows, remaining_lines);
      continue;
    }

    // A wrong column count is reported before any bad value on the line (as if the line were split
    // first); the count is only taken on the way to an error.
    const auto fail = [&](const std::string& message) {
      const std::size_t got = static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
      if (got != columns) {
        throw FormatError(path, where_line(line_number),
                          "expected " + std::to_string(columns) + " columns, got " + std::to_string(got));
      }
      throw FormatError(path, where_line(line_number), message);
    };
    // Each field: blanks, an optional '+', what from_chars reads, blanks, then ',' or the line's end.
    // Anything else goes the slow way, to the message that names it.
    double values[7] = {};
    const char* p = line.data();
    const char* const end = line.data() + line.size();
    for (std::size_t c = 0; c < columns; ++c) {
      const char* const field = p;
      while (p < end && is_blank(*p)) ++p;
      if (p < end && *p == '+') ++p;
      double v = 0.0;
      const auto [ptr, ec] = std::from_chars(p, end, v);
      const char* q = ptr;
      while (q < end && is_blank(*q)) ++q;
      const bool last = c + 1 == columns;
      if (ec != std::errc() || (q != end && *q != ',') || !std::isfinite(v)) {
        const char* field_end = std::find(field, end, ',');
        fail(field_message(trim(std::string_view(field, static_cast<std::size_t>(field_end - field))),
                           kNames[c]));
      }
      if (last != (q == end)) fail("");  // too few or too many fields
      values[c] = v;
      p = q + 1;
    }
    if (!rows.empty() && !(values[0] > rows.back().t_s)) {
      throw FormatError(path, where_line(line_number),
                        "column 't': t must be strictly increasing (previous row " +
                            detail::number_text(rows.back().t_s) + ", this row " +
                            detail::number_text(values[0]) + ")");
    }
    rows.push_back({values[0], values[1], values[2], values[3], values[4], values[5], values[6]});
    last_data_line = line_number;
  }

  if (!have_header) {
    throw FormatError(path, "", "no header line: expected 't,x,y' or 't,x,y,dx,dy,ddx,ddy'");
  }
  if (rows.size() < kMinRows) {
    throw FormatError(path, last_data_line == 0 ? "" : where_line(last_data_line),
                      "the table has " + std::to_string(rows.size()) + " data row" +
                          (rows.size() == 1 ? "" : "s") + ", at least " + std::to_string(kMinRows) +
                          " are needed");
  }
  try {
    return core::TableCurve(std::move(rows), has_derivatives);
  } catch (const std::invalid_argument& e) {
    throw FormatError(path, "", e.what());
  }
}

core::TableCurve load_table_csv(const std::string& path) {
  // The bytes mapped where the page cache holds them: no copy into fresh memory, whose page faults
  // cost more than the parse. What cannot be mapped (an empty file, a pipe) is read.
  QFile file(QString::fromStdString(path));
  if (file.open(QIODevice::ReadOnly) && file.size() > 0) {
    if (const uchar* data = file.map(0, file.size()); data != nullptr) {
      return parse_table_csv(
          std::string_view(reinterpret_cast<const char*>(data), static_cast<std::size_t>(file.size())), path);
    }
  }
  const QByteArray bytes = detail::read_file_bytes(path);
  return parse_table_csv(std::string_view(bytes.constData(), static_cast<std::size_t>(bytes.size())), path);
}

}  // namespace ts::formats
