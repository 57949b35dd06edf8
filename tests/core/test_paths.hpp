#pragma once
// A readable vocabulary for test paths: Straight{v, t}, Arc{v, w, t}, TurnInPlace{angle, rate}.
#include <numbers>

#include "trackstation/core/trajectory.hpp"

namespace ts::core::testing {

inline constexpr double kPi = std::numbers::pi;

/// Section V: from (0, 0, 0) at 0.1 m/s, heading +90 deg at 20, 40 and 60 s, 80 s, Ts 0.1 s.
inline Trajectory paper_square(double ts = 0.1) {
  SegmentPath path{{0, 0, 0},
                   {Straight{0.1, 20}, HeadingChange{kPi / 2}, Straight{0.1, 20}, HeadingChange{kPi / 2},
                    Straight{0.1, 20}, HeadingChange{kPi / 2}, Straight{0.1, 20}}};
  Trajectory t = sample_segments(path, ts);
  t.robot_initial = Pose{0, -0.5, 0};
  return t;
}

/// Section VI, second path: 0.2 m/s, omega rows until 15, 27, 36, 47.2 s; reference from (0, 0, -0.2).
inline Trajectory paper_arcs(double ts = 0.1) {
  ArcSequence seq{{0, 0, -0.2}, 0.2, {{15, 0.025}, {27, 0.30}, {36, -0.14}, {47.2, 0.287}}};
  Trajectory t = sample_segments(to_segment_path(seq), ts);
  t.robot_initial = Pose{0, -0.5, 0};
  return t;
}

}  // namespace ts::core::testing
