#pragma once
// Dead reckoning from incremental encoder counts (exact arc per update).

#include <cstdint>

#include "trackstation/core/kinematics.hpp"

namespace ts::core {

class Odometry {
 public:
  Odometry(DriveGeometry geometry, double counts_per_wheel_rev)
      : geometry_(geometry),
        metres_per_count_(2.0 * std::numbers::pi * geometry.wheel_radius_m / counts_per_wheel_rev) {}
  void reset(const Pose& pose) { pose_ = pose; }
  /// Advances by the count increments of each wheel since the last update.
  void update(double left_counts_delta, double right_counts_delta) {
    const double dl = left_counts_delta * metres_per_count_;
    const double dr = right_counts_delta * metres_per_count_;
    // Eqs. 3-4 on distances, then Eq. 6 integrated exactly (the increment is an arc).
    pose_ = integrate_exact(pose_, BodyVelocity{(dl + dr) / 2.0, (dr - dl) / geometry_.wheel_base_m}, 1.0);
  }
  const Pose& pose() const { return pose_; }
  double metres_per_count() const { return metres_per_count_; }

 private:
  DriveGeometry geometry_;
  double metres_per_count_;
  Pose pose_{};
};

}  // namespace ts::core
