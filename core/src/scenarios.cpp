#include "trackstation/core/scenarios.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>
#include <stdexcept>

#include "wheel_period.hpp"

namespace ts::core {
namespace {

constexpr std::array kSlipSpecs{
    ControllerParameterSpec{"fraction", 0.2, 0, false, 1, "-", "rim speed lost at the ground, both wheels"},
    ControllerParameterSpec{"left_extra", 0.0, 0, false, 1, "-", "additional slip of the left wheel"},
    ControllerParameterSpec{"start_s", 20.0, 0, false, 1e9, "s", "slip acts from this time ..."},
    ControllerParameterSpec{"end_s", 40.0, 0, false, 1e9, "s", "... until this time"},
};
constexpr std::array kNoiseSpecs{
    ControllerParameterSpec{"std_counts", 50.0, 0, false, 1e6, "counts",
                            "standard deviation of each encoder reading's noise"},
};
constexpr std::array kLatencySpecs{
    ControllerParameterSpec{"delay_s", 0.05, 0, false, 1.0, "s", "measurement to actuation delay"},
};
constexpr std::array kRadiusSpecs{
    ControllerParameterSpec{"factor", 1.02, 0.5, false, 2.0, "-", "true wheel radius / the profile's"},
};

constexpr std::array kScenarios{
    ScenarioInfo{"slip", "a fraction of the wheels' rim speed lost over a time window", kSlipSpecs},
    ScenarioInfo{"encoder-noise", "read noise on every encoder reading", kNoiseSpecs},
    ScenarioInfo{"latency", "the command reaches the motor drivers delay_s after the measurement",
                 kLatencySpecs},
    ScenarioInfo{"wrong-wheel-radius", "the true wheel radius differs from the controller's model",
                 kRadiusSpecs},
};

std::string number_text(double value) {
  std::array<char, 32> buffer{};
  const auto [end, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return ec == std::errc() ? std::string(buffer.data(), end) : std::string("?");
}

const ScenarioInfo& info_or_throw(std::string_view name) {
  for (const ScenarioInfo& info : kScenarios) {
    if (info.name == name) return info;
  }
  std::string names;
  for (const ScenarioInfo& info : kScenarios) names += (names.empty() ? "" : ", ") + std::string(info.name);
  throw std::invalid_argument("unknown scenario '" + std::string(name) + "' (known: " + names + ")");
}

}  // namespace

std::vector<std::string> scenario_names() {
  std::vector<std::string> out;
  for (const ScenarioInfo& info : kScenarios) out.emplace_back(info.name);
  return out;
}

std::span<const ScenarioInfo> scenario_infos() {
  return kScenarios;
}

ControllerParameters resolved_scenario_parameters(const ScenarioChoice& scenario) {
  const ScenarioInfo& info = info_or_throw(scenario.name);
  const std::string who = "scenario " + scenario.name;
  for (const auto& [key, value] : scenario.parameters) {
    const ControllerParameterSpec* spec = nullptr;
    for (const ControllerParameterSpec& s : info.parameters) {
      if (s.name == key) spec = &s;
    }
    if (spec == nullptr) {
      std::string names;
      for (const ControllerParameterSpec& s : info.parameters)
        names += (names.empty() ? "" : ", ") + std::string(s.name);
      throw std::invalid_argument(who + ": unknown parameter '" + key + "' (parameters: " + names + ")");
    }
    if (!std::isfinite(value) || value < spec->min_value || value > spec->max_value) {
      throw std::invalid_argument(who + ": parameter " + key + " = " + number_text(value) + ": must be >= " +
                                  number_text(spec->min_value) + " and <= " + number_text(spec->max_value));
    }
  }
  ControllerParameters out;
  for (const ControllerParameterSpec& s : info.parameters) {
    const auto it = scenario.parameters.find(s.name);
    out[std::string(s.name)] = it != scenario.parameters.end() ? it->second : s.default_value;
  }
  if (scenario.name == "slip" && !(out.at("end_s") > out.at("start_s")))
    throw std::invalid_argument(who + ": end_s (" + number_text(out.at("end_s")) +
                                ") must be after start_s (" + number_text(out.at("start_s")) + ")");
  return out;
}

ScenarioEffects scenario_effects(const std::vector<ScenarioChoice>& scenarios) {
  ScenarioEffects e;
  std::set<std::string> seen;
  for (const ScenarioChoice& s : scenarios) {
    const ControllerParameters p = resolved_scenario_parameters(s);
    if (!seen.insert(s.name).second) throw std::invalid_argument("scenario " + s.name + " given twice");
    if (s.name == "slip") {
      e.slip = true;
      e.slip_fraction = p.at("fraction");
      e.slip_left_extra = p.at("left_extra");
      e.slip_start_s = p.at("start_s");
      e.slip_end_s = p.at("end_s");
    } else if (s.name == "encoder-noise") {
      e.encoder_noise = true;
      e.encoder_noise_counts_std = p.at("std_counts");
    } else if (s.name == "latency") {
      e.latency_s = p.at("delay_s");
    } else {
      e.wheel_radius_factor = p.at("factor");
    }
  }
  return e;
}

std::string describe_scenario(const ScenarioChoice& scenario) {
  const ScenarioInfo& info = info_or_throw(scenario.name);
  const ControllerParameters p = resolved_scenario_parameters(scenario);
  std::string text = scenario.name;
  for (const ControllerParameterSpec& s : info.parameters)
    text += " " + std::string(s.name) + "=" + number_text(p.at(std::string(s.name)));
  return text;
}

// ---------------------------------------------------------------------------------------------

namespace {
RobotProfile true_robot(const RobotProfile& nominal, const ScenarioEffects& e) {
  RobotProfile p = nominal;
  if (e.slip) {
    p.disturbances.wheel_slip_fraction = e.slip_fraction;
    p.disturbances.wheel_slip_left_extra = e.slip_left_extra;
    p.disturbances.slip_start_s = e.slip_start_s;
    p.disturbances.slip_end_s = e.slip_end_s;
  }
  if (e.encoder_noise) p.disturbances.encoder_noise_counts_std = e.encoder_noise_counts_std;
  // The wheel is larger (or smaller) than the model says; the drivers still limit its angular speed
  // and acceleration as before (their limits in rad/s are the nominal ones).
  p.geometry.wheel_radius_m *= e.wheel_radius_factor;
  p.limits.max_wheel_speed_mps *= e.wheel_radius_factor;
  p.limits.max_wheel_accel_mps2 *= e.wheel_radius_factor;
  return p;
}
}  // namespace

ScenarioPlant::ScenarioPlant(const RobotProfile& nominal, const ScenarioEffects& effects, std::uint64_t seed)
    : nominal_(nominal),
      effects_(effects),
      body_(true_robot(nominal, effects), seed),
      odometry_(nominal.geometry, nominal.counts_per_wheel_rev()) {}

void ScenarioPlant::reset(const Pose& pose) {
  body_.reset(pose);
  odometry_.reset(pose);
  head_ = size_ = 0;
  active_radps_ = {};
  measured_wheels_ = {};
  saturated_ = false;
}

void ScenarioPlant::advance(const BodyVelocity& command, double dt_s) {
  const DriveGeometry& g = nominal_.geometry;  // the controller's model turns (v, w) into setpoints
  const WheelSpeeds set_mps = wheel_speeds_from_body(command, g.wheel_base_m);  // Eqs. 1-2
  if (size_ == kMaxPendingCommands)
    throw std::invalid_argument("latency: more than " + std::to_string(kMaxPendingCommands) +
                                " commands in flight (delay_s too large for this Ts)");
  queue_[(head_ + size_) % kMaxPendingCommands] =
      Pending{body_.time_s() + effects_.latency_s,
              WheelSpeeds{set_mps.left_mps / g.wheel_radius_m, set_mps.right_mps / g.wheel_radius_m}};
  ++size_;
  const detail::WheelPeriod period = detail::step_wheel_period(
      body_, odometry_, nominal_.driver.inner_rate_hz, dt_s, [&](double time_s, double step_dt) {
        // The newest command whose time has come (half an inner period of tolerance for rounding).
        while (size_ > 0 && queue_[head_].apply_at_s <= time_s + 0.5 * step_dt) {
          active_radps_ = queue_[head_].setpoint_radps;
          head_ = (head_ + 1) % kMaxPendingCommands;
          --size_;
        }
        return active_radps_;
      });
  saturated_ = period.saturated;
  measured_wheels_ = period.measured_mps;
}

}  // namespace ts::core
