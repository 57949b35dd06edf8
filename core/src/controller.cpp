#include "trackstation/core/controller.hpp"

namespace ts::core {

Gains gains_at(const GainMode& mode, double v_r_mps, double omega_r_radps) {
  if (const auto* fixed = std::get_if<FixedGains>(&mode)) return {fixed->k1, fixed->k2, fixed->k3};
  const auto& s = std::get<ScheduledGains>(mode);
  return scheduled_gains(s.zeta, s.g, v_r_mps, omega_r_radps);  // Eqs. 21-22
}

ControlOutput LinearTrackingController::step(const ReferenceSample& reference, const Pose& measured,
                                             double /*dt_s*/) {
  ControlOutput out;
  out.error = tracking_error(reference.pose(), measured);               // Eq. 11
  out.gains = gains_at(mode_, reference.v_mps, reference.omega_radps);  // Table 1 or Eqs. 21-22
  out.command =
      linear_tracking_law(reference.v_mps, reference.omega_radps, out.error, out.gains);  // Eqs. 13, 17
  return out;
}

}  // namespace ts::core
