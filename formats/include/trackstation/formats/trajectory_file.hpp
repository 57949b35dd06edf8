#pragma once
// The trajectory file (JSON, versioned; docs/file-formats.md) and the sampled CSV form.
// Loading is all-or-nothing: a result, or a FormatError naming file, JSON path and reason.

#include <optional>
#include <string>
#include <string_view>

#include "trackstation/core/trajectory.hpp"
#include "trackstation/formats/errors.hpp"
#include "trackstation/formats/trajectory_document.hpp"

namespace ts::formats {

inline constexpr const char* kTrajectoryFormat = "trackstation.trajectory";
inline constexpr int kTrajectoryVersion = 1;

struct TrajectoryFile {
  std::string path;  // where it was read from
  std::string name;  // "name", or the file's base name when absent
  std::string description;
  double sample_time_s{0.1};    // the sample time used: the override when given, else the file's
  core::Trajectory trajectory;  // sampled at sample_time_s (or the override given to the loader)
};

/// Reads and samples a trajectory file. sample_time_override_s replaces the file's
/// sample_time_s when given; it must be > 0 and finite (FormatError at "sample time override"
/// otherwise). Throws FormatError.
TrajectoryFile load_trajectory_file(const std::string& path,
                                    std::optional<double> sample_time_override_s = {});

/// Same, from JSON text (path is used in messages, as the default name, and to resolve a table's
/// relative "file"; with an empty path, relative files are resolved against the current directory).
TrajectoryFile parse_trajectory_json(const std::string& json_text, const std::string& path,
                                     std::optional<double> sample_time_override_s = {});

/// Samples a document (parse_trajectory_json is parse_trajectory_document followed by this): the
/// name (or `path`'s base name), the sample time (or the override), reference_start and
/// robot_initial. `path` is used in messages and to resolve a table's relative file (empty: the
/// current directory). Throws FormatError at "$.path" (or "$.path.file" for the table's CSV) for
/// what the core refuses, and at "sample time override".
TrajectoryFile sample_trajectory_document(const TrajectoryDocument& document, const std::string& path,
                                          std::optional<double> sample_time_override_s = {});

/// Reads the sampled CSV form: header "t,x,y" with optional "dx,dy,ddx,ddy" (all four or none),
/// '#' comment lines and blank lines ignored. Throws FormatError naming the line.
core::TableCurve load_table_csv(const std::string& path);
core::TableCurve parse_table_csv(std::string_view csv_text, const std::string& path);

/// A trajectory straight from a CSV table (the --reference option): forward driving, start at t=0,
/// named after the file's base name. Throws FormatError (also for a non-positive sample time).
core::Trajectory trajectory_from_table_csv(const std::string& path, double sample_time_s);

}  // namespace ts::formats
