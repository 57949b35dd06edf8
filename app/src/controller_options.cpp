#include "controller_options.hpp"

#include <algorithm>
#include <stdexcept>

#include "cli_common.hpp"
#include "trackstation/formats/controller_file.hpp"
#include "trackstation/formats/trajectory_file.hpp"

namespace ts::app {

core::ControllerParameters parse_parameter_list(const QString& option, const QString& text) {
  core::ControllerParameters out;
  const std::string where = "--" + option.toStdString() + ": ";
  if (text.trimmed().isEmpty()) return out;
  for (const QString& item : text.split(',')) {
    const qsizetype eq = item.indexOf('=');
    const QString key = item.left(eq).trimmed();
    if (eq <= 0 || key.isEmpty())
      throw CliError(where + "expected NAME=VALUE[,NAME=VALUE...], got '" + item.toStdString() + "'");
    bool ok = false;
    const double value = item.mid(eq + 1).trimmed().toDouble(&ok);
    if (!ok)
      throw CliError(where + key.toStdString() + ": expected a number, got '" +
                     item.mid(eq + 1).toStdString() + "'");
    if (out.contains(key.toStdString())) throw CliError(where + key.toStdString() + " given twice");
    out[key.toStdString()] = value;
  }
  return out;
}

void add_controller_options(QCommandLineParser& parser, bool with_gains) {
  QString names;
  for (const std::string& n : core::controller_names())
    names += (names.isEmpty() ? "" : "|") + QString::fromStdString(n);
  parser.addOption({"controller",
                    "Tracking law (docs/controllers.md): " + names + ". Default linear (the paper's).",
                    "NAME", "linear"});
  parser.addOption(
      {"controller-file",
       "A controller file (JSON, docs/controllers.md; sweep writes its best set as one): the law and "
       "its parameters, instead of --controller, --controller-params and --gains.",
       "FILE.json"});
  parser.addOption(
      {"controller-params",
       "The law's parameters, e.g. kx=1,ky=40 (docs/controllers.md lists each law's; defaults for "
       "the rest).",
       "K=V,..."});
  if (with_gains) {
    parser.addOption(
        {"gains",
         "linear and nonlinear: fixed:K1,K2,K3 or scheduled:ZETA,G (Eqs. 21-22). Default fixed:0.8,3.0,0.8 "
         "(Table 1).",
         "MODE", kDefaultGains});
  }
}

ControllerChoice parse_controller_options(const QCommandLineParser& parser, bool with_gains) {
  ControllerChoice c;
  if (parser.isSet("controller-file")) {
    for (const char* other : {"controller", "controller-params"}) {
      if (parser.isSet(other))
        throw CliError(std::string("--controller-file: give the law in the file or with --") + other +
                       ", not both");
    }
    if (with_gains && parser.isSet("gains"))
      throw CliError("--controller-file: give the gains in the file or with --gains, not both");
    const formats::ControllerFile file =
        formats::load_controller_file(parser.value("controller-file").toStdString());
    c.name = file.controller;
    c.parameters = file.parameters;
    return c;
  }
  const QString name = parser.value("controller");
  if (!core::find_controller(name.toStdString())) {
    QStringList names;
    for (const std::string& n : core::controller_names()) names << QString::fromStdString(n);
    throw CliError("--controller: expected " + names.join('|').toStdString() + ", got '" +
                   name.toStdString() + "'");
  }
  c.name = name.toStdString();
  if (parser.isSet("controller-params"))
    c.parameters = parse_parameter_list("controller-params", parser.value("controller-params"));
  const bool gain_law = c.name == "linear" || c.name == "nonlinear";
  if (with_gains && parser.isSet("gains")) {
    if (!gain_law)
      throw CliError("--gains: applies to the linear and nonlinear laws; give " + c.name +
                     "'s parameters with --controller-params (docs/controllers.md)");
    for (const char* key : {"k1", "k2", "k3", "zeta", "g"}) {
      if (c.parameters.contains(key))
        throw CliError("--gains and --controller-params both set the gains; give one of them");
    }
    c.parameters = core::parameters_from_gains(parse_gains("gains", parser.value("gains")));
    c.gains_given = true;
  }
  try {
    (void)core::resolved_parameters(c.name, c.parameters);
  } catch (const std::invalid_argument& e) {
    throw CliError(std::string("--controller-params: ") + e.what());
  }
  return c;
}

core::ControllerParameters resolved(const ControllerChoice& choice) {
  return core::resolved_parameters(choice.name, choice.parameters);
}

std::string describe_controller(const ControllerChoice& choice) {
  if (choice.name == "linear" || choice.name == "nonlinear")
    return choice.name + ", " + describe_gains(core::gains_from_parameters(choice.name, choice.parameters));
  std::string params = core::describe_parameters(choice.name, resolved(choice));
  std::replace(params.begin(), params.end(), ',', ' ');
  return params.empty() ? choice.name : choice.name + " " + params;
}

void add_scenario_option(QCommandLineParser& parser) {
  QString names;
  for (const std::string& n : core::scenario_names())
    names += (names.isEmpty() ? "" : "|") + QString::fromStdString(n);
  parser.addOption({"scenario",
                    "Robustness scenario on the robot plant (repeatable; docs/controllers.md): " + names +
                        ", with parameters after a colon, e.g. slip:fraction=0.3,start_s=20,end_s=30.",
                    "NAME[:K=V,...]"});
}

std::vector<core::ScenarioChoice> parse_scenarios(const QCommandLineParser& parser) {
  std::vector<core::ScenarioChoice> out;
  for (const QString& text : parser.values("scenario")) {
    const qsizetype colon = text.indexOf(':');
    core::ScenarioChoice c;
    c.name = (colon < 0 ? text : text.left(colon)).trimmed().toStdString();
    if (colon >= 0)
      c.parameters = parse_parameter_list("scenario " + QString::fromStdString(c.name), text.mid(colon + 1));
    out.push_back(std::move(c));
  }
  try {
    (void)core::scenario_effects(out);
  } catch (const std::invalid_argument& e) {
    throw CliError(std::string("--scenario: ") + e.what());
  }
  return out;
}

std::string describe_scenarios(const std::vector<core::ScenarioChoice>& scenarios) {
  std::string text;
  for (const core::ScenarioChoice& s : scenarios)
    text += (text.empty() ? "" : "; ") + core::describe_scenario(s);
  return text;
}

void add_experiment_options(QCommandLineParser& parser) {
  parser.addPositionalArgument(
      "TRAJECTORY", "Trajectory file (JSON, docs/file-formats.md), or a bundled one by name (paper_square).");
  parser.addOptions({
      {"plant", "Simulated plant: robot (wheel-level, odometry; default) or ideal (Eq. 6).", "robot|ideal",
       "robot"},
      {"integrator", "Ideal plant only: exact (arc) or euler integration of Eq. 6. Default exact.",
       "exact|euler", "exact"},
      {"seed", "Seed of the robot plant's noise (the same for every run). Default 1.", "N", "1"},
      {"profile",
       "Robot profile (JSON, docs/robot-profile.md), or a bundled one by name. Default: the built-in paper "
       "robot.",
       "FILE"},
      {"ts", "Control sample time [s]. Default: the file's sample_time_s, else 0.1.", "SECONDS"},
      {"initial",
       "Robot start pose [m, m, rad]. Default: the file's robot_initial, else the first reference pose.",
       "X,Y,THETA"},
  });
  add_scenario_option(parser);
}

core::ExperimentSetup parse_experiment(const QCommandLineParser& parser, QString* trajectory_path) {
  const QStringList positional = parser.positionalArguments();
  if (positional.size() != 1)
    throw CliError(positional.isEmpty()
                       ? std::string("missing TRAJECTORY (a trajectory JSON file)")
                       : "expected one TRAJECTORY, got " + std::to_string(positional.size()));
  core::ExperimentSetup setup;
  const QString plant = parse_choice("plant", parser.value("plant"), {"robot", "ideal"});
  setup.plant = plant == "ideal" ? core::PlantKind::kIdeal : core::PlantKind::kRobot;
  if (parser.isSet("integrator")) {
    const QString integrator = parse_choice("integrator", parser.value("integrator"), {"exact", "euler"});
    if (setup.plant != core::PlantKind::kIdeal)
      throw CliError("--integrator: applies to the ideal plant only");
    setup.integrator = integrator == "euler" ? core::Integrator::kEuler : core::Integrator::kExact;
  }
  setup.scenarios = parse_scenarios(parser);
  if (!setup.scenarios.empty() && setup.plant != core::PlantKind::kRobot)
    throw CliError("--scenario: the scenarios act on the wheel-level robot: not with --plant ideal");
  if (parser.isSet("seed")) setup.seed = parse_seed("seed", parser.value("seed"));
  std::optional<double> ts_s;
  if (parser.isSet("ts")) ts_s = parse_positive("ts", parser.value("ts"));
  std::optional<core::Pose> initial;
  if (parser.isSet("initial")) initial = parse_pose("initial", parser.value("initial"));
  if (parser.isSet("profile")) setup.profile = load_profile_option(parser.value("profile"));
  *trajectory_path = resolve_input(positional.front(), QStringLiteral("trajectories"));
  require_file("TRAJECTORY", *trajectory_path);
  setup.trajectory = formats::load_trajectory_file(trajectory_path->toStdString(), ts_s).trajectory;
  require_samples(setup.trajectory, *trajectory_path);
  setup.initial =
      initial ? *initial : setup.trajectory.robot_initial.value_or(setup.trajectory.samples.front().pose());
  return setup;
}

std::string describe_experiment(const core::ExperimentSetup& setup) {
  std::string text =
      setup.plant == core::PlantKind::kIdeal
          ? std::string(setup.integrator == core::Integrator::kEuler ? "ideal plant (Euler)" : "ideal plant")
          : "robot plant, seed " + std::to_string(setup.seed);
  if (!setup.scenarios.empty()) text += ", scenario " + describe_scenarios(setup.scenarios);
  return text;
}

}  // namespace ts::app
