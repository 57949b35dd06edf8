// The sampled CSV table (docs/file-formats.md, "Sampled CSV").
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "trackstation/formats/json_reader.hpp"
#include "trackstation/formats/trajectory_file.hpp"

namespace ts::formats {

namespace {

constexpr std::string_view kShortHeader = "t,x,y";
constexpr std::string_view kLongHeader = "t,x,y,dx,dy,ddx,ddy";
constexpr std::size_t kMinRows = 3;

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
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

std::string where_line(std::size_t line) {
  return "line " + std::to_string(line);
}

}  // namespace

core::TableCurve parse_table_csv(const std::string& csv_text, const std::string& path) {
  static constexpr const char* kNames[] = {"t", "x", "y", "dx", "dy", "ddx", "ddy"};
  std::string_view text = csv_text;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 byte order mark

  bool have_header = false;
  bool has_derivatives = false;
  std::size_t columns = 0;
  std::vector<core::TableRow> rows;
  std::size_t line_number = 0;
  std::size_t last_data_line = 0;

  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t newline = text.find('\n', begin);
    const std::string_view raw =
        text.substr(begin, newline == std::string_view::npos ? std::string_view::npos : newline - begin);
    begin = newline == std::string_view::npos ? text.size() + 1 : newline + 1;
    ++line_number;
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;

    const std::vector<std::string_view> fields = split_fields(line);
    if (!have_header) {
      std::string normalised;
      for (std::string_view f : fields) normalised += (normalised.empty() ? "" : ",") + std::string(f);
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
      continue;
    }

    if (fields.size() != columns) {
      throw FormatError(
          path, where_line(line_number),
          "expected " + std::to_string(columns) + " columns, got " + std::to_string(fields.size()));
    }
    double values[7] = {};
    for (std::size_t c = 0; c < columns; ++c) {
      const std::string_view f = fields[c];
      const std::string column = std::string("column '") + kNames[c] + "'";
      if (f.empty()) throw FormatError(path, where_line(line_number), column + ": empty value");
      std::string_view digits = f;
      if (digits.front() == '+') digits.remove_prefix(1);
      double v = 0.0;
      const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
      if (ec == std::errc::result_out_of_range) {
        throw FormatError(path, where_line(line_number),
                          column + ": '" + std::string(f) + "' is out of range");
      }
      if (ec != std::errc() || ptr != digits.data() + digits.size()) {
        throw FormatError(path, where_line(line_number),
                          column + ": '" + std::string(f) + "' is not a number");
      }
      if (!std::isfinite(v)) {
        throw FormatError(path, where_line(line_number),
                          column + ": must be a finite number (got '" + std::string(f) + "')");
      }
      values[c] = v;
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
  const QByteArray bytes = detail::read_file_bytes(path);
  return parse_table_csv(bytes.toStdString(), path);
}

}  // namespace ts::formats
