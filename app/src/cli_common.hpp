#pragma once
// Shared pieces of the trackstation subcommands: option values (gains, poses, numbers), the
// error that ends a command with exit code 2, locale-free number formatting, a small ordered
// JSON writer, and all-or-nothing output files.
//
// Thread: the main thread (the commands run there, before any event loop).

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <QByteArray>
#include <QCommandLineParser>
#include <QString>
#include <QStringList>

#include "trackstation/formats/json_writer.hpp"

#include "trackstation/core/controller.hpp"
#include "trackstation/core/robot_profile.hpp"
#include "trackstation/core/trajectory.hpp"

namespace ts::app {

using formats::format_shortest;
using formats::json_escape;
using formats::JsonWriter;

/// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitInfeasible = 1;  // `check`: the trajectory does not fit the robot
inline constexpr int kExitUsage = 2;       // bad options, unreadable or invalid files, unwritable outputs
inline constexpr int kExitInternal = 3;    // a bug: an unexpected exception

/// A problem with the command line or a file: one line, exit code 2. what() has no prefix;
/// main adds "trackstation <command>: ".
class CliError : public std::runtime_error {
 public:
  explicit CliError(const std::string& message) : std::runtime_error(message) {}
};

// ---------------------------------------------------------------------------------------------
// Parsing option values. Each throws CliError naming the option and the text it got.

/// "fixed:K1,K2,K3" or "scheduled:ZETA,G" (Eqs. 21-22).
core::GainMode parse_gains(const QString& option, const QString& text);
/// "X,Y,THETA" in metres and radians.
core::Pose parse_pose(const QString& option, const QString& text);
/// A finite number > 0.
double parse_positive(const QString& option, const QString& text);
std::uint64_t parse_seed(const QString& option, const QString& text);
/// One of `choices` (exact, lower case).
QString parse_choice(const QString& option, const QString& text, const QStringList& choices);

/// --baud N: a positive integer.
qint32 parse_baud(const QString& text);

// ---------------------------------------------------------------------------------------------
// Options shared by the commands that talk to a robot (`run`, `gui`). Each throws CliError.

/// The trajectory is an option (--trajectory FILE): any positional argument is refused
/// ("unexpected argument 'X' (the trajectory is given with --trajectory FILE)").
void reject_positional_arguments(const QCommandLineParser& parser);
/// --port DEVICE's value (set): never empty.
QString parse_port(const QCommandLineParser& parser);
/// --speed N (set): a number > 0, for --simulated only.
double parse_simulated_speed(const QCommandLineParser& parser, bool simulated);

/// Parses `arguments` (arguments[0] is the command name) without exiting the process.
/// Throws CliError for unknown options and missing values.
void parse_or_throw(QCommandLineParser& parser, const QStringList& arguments);

/// The parser's help text with the usage line naming "trackstation <command>".
QString help_text(const QCommandLineParser& parser, const QString& command);

/// The default gains (Table 1): fixed k1 = 0.8, k2 = 3.0, k3 = 0.8.
inline constexpr const char* kDefaultGains = "fixed:0.8,3.0,0.8";

/// "fixed gains k1=0.8 k2=3 k3=0.8" / "scheduled gains zeta=0.2 g=30".
std::string describe_gains(const core::GainMode& mode);
/// "fixed gains" / "scheduled gains".
std::string gains_kind(const core::GainMode& mode);

// ---------------------------------------------------------------------------------------------
// Numbers, locale independent.

/// printf("%.17g"): reads back to the same double.
std::string format_g17(double value);
/// For humans: `digits` significant digits ("0.0123").
std::string format_human(double value, int digits = 4);

// ---------------------------------------------------------------------------------------------
// Outputs: validated before any work, written at the end through QSaveFile.

/// An input file must exist and be a regular file: CliError "WHAT: PATH: no such file" otherwise
/// ("PATH: no such file" when `what` is empty: a positional argument).
void require_file(const QString& what, const QString& path);
/// The bundled example files (trajectories/, profiles/): DATADIR/trackstation found from the
/// executable's directory (BINDIR/../share/trackstation when installed, build/share/trackstation in a
/// build tree, which mirrors the installed layout). Never the source tree. docs/install.md.
QString bundled_data_dir();
/// An input file named on the command line: `path` itself when it exists or has a directory part;
/// else the bundled file `bundled_data_dir()/SUBDIR/path` (".json" appended when `path` has no
/// suffix) when there is one, so `paper_square` names the bundled trajectory from any directory;
/// else `path` (require_file then says it does not exist). `subdir`: "trajectories" or "profiles".
QString resolve_input(const QString& path, const QString& subdir);
/// --profile FILE: the built-in paper robot when `path` is empty, else the file or the bundled profile
/// of that name (resolve_input, require_file, then formats::load_profile_file, whose errors name the
/// file and the JSON path).
core::RobotProfile load_profile_option(const QString& path);
/// A trajectory read from `path` must have samples: CliError "PATH: the trajectory has no samples".
void require_samples(const core::Trajectory& trajectory, const QString& path);
/// An output file's parent directory must exist and the path must not be a directory.
void check_output_file(const QString& option, const QString& path);
/// An output directory must be a directory if it exists, else creatable (its nearest existing
/// ancestor is a writable directory).
void check_output_dir(const QString& option, const QString& path);
/// Writes the whole file or nothing (QSaveFile). Throws CliError naming the file.
void write_file_atomically(const QString& path, const QByteArray& bytes);

/// A trajectory's short name for titles: the file's base name ("paper_square").
QString file_stem(const QString& path);

}  // namespace ts::app
