#include "cli_common.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <system_error>

#include <QCoreApplication>
#include <QDir>
#include <QFileInfo>
#include <QSaveFile>

#include "trackstation/formats/profile_file.hpp"

#ifndef TS_DATA_DIR_FROM_BINDIR
#define TS_DATA_DIR_FROM_BINDIR "../share/trackstation"
#endif

namespace ts::app {
namespace {

std::string quote(const QString& text) {
  return "'" + text.toStdString() + "'";
}

/// A finite double from the whole of `text` (no locale, no trailing junk).
std::optional<double> to_double(const QString& text) {
  const std::string s = text.trimmed().toStdString();
  if (s.empty()) return std::nullopt;
  double value = 0;
  const char* begin = s.data();
  if (*begin == '+') ++begin;
  const auto [ptr, ec] = std::from_chars(begin, s.data() + s.size(), value);
  if (ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

/// Exactly `count` comma-separated finite numbers, or nullopt.
std::optional<std::vector<double>> number_list(const QString& text, int count) {
  const QStringList parts = text.split(',');
  if (parts.size() != count) return std::nullopt;
  std::vector<double> out;
  for (const QString& p : parts) {
    const auto v = to_double(p);
    if (!v) return std::nullopt;
    out.push_back(*v);
  }
  return out;
}

}  // namespace

core::GainMode parse_gains(const QString& option, const QString& text) {
  const std::string expected =
      "--" + option.toStdString() + ": expected fixed:K1,K2,K3 or scheduled:ZETA,G, got ";
  if (text.startsWith("fixed:")) {
    const auto v = number_list(text.mid(6), 3);
    if (!v) throw CliError(expected + quote(text));
    return core::FixedGains{(*v)[0], (*v)[1], (*v)[2]};
  }
  if (text.startsWith("scheduled:")) {
    const auto v = number_list(text.mid(10), 2);
    if (!v) throw CliError(expected + quote(text));
    if (!((*v)[0] > 0.0) || !((*v)[1] > 0.0)) {
      throw CliError("--" + option.toStdString() + ": ZETA and G must be > 0, got " + quote(text));
    }
    return core::ScheduledGains{(*v)[0], (*v)[1]};
  }
  throw CliError(expected + quote(text));
}

core::Pose parse_pose(const QString& option, const QString& text) {
  const auto v = number_list(text, 3);
  if (!v)
    throw CliError("--" + option.toStdString() + ": expected X,Y,THETA (metres, radians), got " +
                   quote(text));
  return {(*v)[0], (*v)[1], (*v)[2]};
}

double parse_positive(const QString& option, const QString& text) {
  const auto v = to_double(text);
  if (!v || !(*v > 0.0)) {
    throw CliError("--" + option.toStdString() + ": expected a number > 0, got " + quote(text));
  }
  return *v;
}

std::uint64_t parse_seed(const QString& option, const QString& text) {
  const std::string s = text.trimmed().toStdString();
  std::uint64_t value = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (s.empty() || ec != std::errc() || ptr != s.data() + s.size()) {
    throw CliError("--" + option.toStdString() + ": expected a non-negative integer, got " + quote(text));
  }
  return value;
}

QString parse_choice(const QString& option, const QString& text, const QStringList& choices) {
  if (choices.contains(text)) return text;
  throw CliError("--" + option.toStdString() + ": expected " + choices.join('|').toStdString() + ", got " +
                 quote(text));
}

qint32 parse_baud(const QString& text) {
  bool ok = false;
  const int baud = text.toInt(&ok);
  if (!ok || baud <= 0) throw CliError("--baud: expected a positive integer, got " + quote(text));
  return baud;
}

void reject_positional_arguments(const QCommandLineParser& parser) {
  if (!parser.positionalArguments().isEmpty())
    throw CliError("unexpected argument " + quote(parser.positionalArguments().front()) +
                   " (the trajectory is given with --trajectory FILE)");
}

QString parse_port(const QCommandLineParser& parser) {
  const QString port = parser.value("port");
  if (port.isEmpty()) throw CliError("--port: empty device name");
  return port;
}

double parse_simulated_speed(const QCommandLineParser& parser, bool simulated) {
  if (!simulated) throw CliError("--speed: applies to --simulated only");
  return parse_positive("speed", parser.value("speed"));
}

void parse_or_throw(QCommandLineParser& parser, const QStringList& arguments) {
  parser.setOptionsAfterPositionalArgumentsMode(QCommandLineParser::ParseAsOptions);
  parser.setSingleDashWordOptionMode(QCommandLineParser::ParseAsLongOptions);
  if (!parser.parse(arguments)) throw CliError(parser.errorText().toStdString());
}

QString help_text(const QCommandLineParser& parser, const QString& command) {
  QString text = parser.helpText();
  const QStringList args = QCoreApplication::arguments();
  const QString argv0 = args.isEmpty() ? QString() : args.first();
  const QString usage = QStringLiteral("Usage: ");
  if (text.startsWith(usage + argv0)) {
    text = usage + QStringLiteral("trackstation ") + command + text.mid(usage.size() + argv0.size());
  }
  return text;
}

std::string describe_gains(const core::GainMode& mode) {
  if (const auto* f = std::get_if<core::FixedGains>(&mode)) {
    return "fixed gains k1=" + format_shortest(f->k1) + " k2=" + format_shortest(f->k2) +
           " k3=" + format_shortest(f->k3);
  }
  const auto& s = std::get<core::ScheduledGains>(mode);
  return "scheduled gains zeta=" + format_shortest(s.zeta) + " g=" + format_shortest(s.g);
}

std::string gains_kind(const core::GainMode& mode) {
  return std::holds_alternative<core::FixedGains>(mode) ? "fixed gains" : "scheduled gains";
}

// ---------------------------------------------------------------------------------------------

std::string format_g17(double value) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::general, 17);
  return ec == std::errc() ? std::string(buf, ptr) : std::string("nan");
}

std::string format_human(double value, int digits) {
  if (value == 0.0) return "0";  // also -0
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::general, digits);
  return ec == std::errc() ? std::string(buf, ptr) : std::string("nan");
}

// ---------------------------------------------------------------------------------------------

void require_file(const QString& what, const QString& path) {
  const std::string where = (what.isEmpty() ? std::string() : what.toStdString() + ": ") + path.toStdString();
  const QFileInfo info(path);
  if (!info.exists()) throw CliError(where + ": no such file");
  if (!info.isFile()) throw CliError(where + ": not a regular file");
}

QString bundled_data_dir() {
  // The build system passes DATADIR/trackstation relative to BINDIR (GNUInstallDirs; packaging/).
  return QDir::cleanPath(QCoreApplication::applicationDirPath() +
                         QStringLiteral("/" TS_DATA_DIR_FROM_BINDIR));
}

QString resolve_input(const QString& path, const QString& subdir) {
  if (path.isEmpty() || path.contains(QLatin1Char('/')) || QFileInfo::exists(path)) return path;
  const QDir dir(bundled_data_dir() + QLatin1Char('/') + subdir);
  QStringList candidates{dir.filePath(path)};
  if (QFileInfo(path).suffix().isEmpty()) candidates << dir.filePath(path + QStringLiteral(".json"));
  for (const QString& candidate : candidates) {
    if (QFileInfo(candidate).isFile()) return candidate;
  }
  return path;
}

core::RobotProfile load_profile_option(const QString& given) {
  if (given.isEmpty()) return core::RobotProfile{};
  const QString path = resolve_input(given, QStringLiteral("profiles"));
  require_file("--profile", path);
  return formats::load_profile_file(path.toStdString());
}

void require_samples(const core::Trajectory& trajectory, const QString& path) {
  if (trajectory.samples.empty()) throw CliError(path.toStdString() + ": the trajectory has no samples");
}

void check_output_file(const QString& option, const QString& path) {
  const QFileInfo info(path);
  if (path.isEmpty()) throw CliError("--" + option.toStdString() + ": empty path");
  if (info.isDir())
    throw CliError("--" + option.toStdString() + ": " + path.toStdString() + " is a directory");
  const QFileInfo parent(info.absolutePath());
  if (!parent.isDir()) {
    throw CliError("--" + option.toStdString() + ": " + path.toStdString() + ": directory " +
                   parent.filePath().toStdString() + " does not exist");
  }
  if (!parent.isWritable()) {
    throw CliError("--" + option.toStdString() + ": " + path.toStdString() + ": directory " +
                   parent.filePath().toStdString() + " is not writable");
  }
}

void check_output_dir(const QString& option, const QString& path) {
  if (path.isEmpty()) throw CliError("--" + option.toStdString() + ": empty path");
  QFileInfo info(QFileInfo(path).absoluteFilePath());
  if (info.exists()) {
    if (!info.isDir())
      throw CliError("--" + option.toStdString() + ": " + path.toStdString() + " is not a directory");
    if (!info.isWritable())
      throw CliError("--" + option.toStdString() + ": " + path.toStdString() + " is not writable");
    return;
  }
  // The nearest existing ancestor decides whether the directory can be created.
  QString ancestor = info.absolutePath();
  while (!QFileInfo::exists(ancestor)) {
    const QString up = QFileInfo(ancestor).absolutePath();
    if (up == ancestor) break;
    ancestor = up;
  }
  const QFileInfo a(ancestor);
  if (!a.isDir() || !a.isWritable()) {
    throw CliError("--" + option.toStdString() + ": cannot create " + path.toStdString() + ": " +
                   ancestor.toStdString() + (a.isDir() ? " is not writable" : " is not a directory"));
  }
}

void write_file_atomically(const QString& path, const QByteArray& bytes) {
  QSaveFile file(path);
  if (!file.open(QIODevice::WriteOnly) || file.write(bytes) != bytes.size() || !file.commit()) {
    throw CliError(path.toStdString() + ": cannot write: " + file.errorString().toStdString());
  }
}

QString file_stem(const QString& path) {
  return QFileInfo(path).completeBaseName();
}

}  // namespace ts::app
