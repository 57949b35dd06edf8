#pragma once
// The trackstation subcommands. Each takes its arguments (arguments[0] is the command name),
// writes its outputs and returns the process exit code; a CliError or formats::FormatError
// thrown out of it means exit code 2 (main prints the message).
//
// Thread: the main thread, with a QApplication constructed (the plots are QWidgets).

#include <QCommandLineParser>
#include <QStringList>

namespace ts::app {

/// `trackstation simulate TRAJECTORY [options]`: a closed-loop run on a simulated plant.
int run_simulate(const QStringList& arguments);
/// `trackstation check TRAJECTORY [options]`: validation, feasibility and gain design.
int run_check(const QStringList& arguments);
/// `trackstation run --port DEVICE|--simulated --trajectory FILE [options]`: a run on the robot.
int run_run(const QStringList& arguments);

/// The options of each command (shared by the command and `trackstation help COMMAND`).
void add_simulate_options(QCommandLineParser& parser);
void add_check_options(QCommandLineParser& parser);
void add_run_options(QCommandLineParser& parser);

}  // namespace ts::app
