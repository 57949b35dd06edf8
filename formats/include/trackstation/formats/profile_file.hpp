#pragma once
// The robot profile file (JSON; docs/robot-profile.md). Every field is optional and defaults to
// core::RobotProfile's value; unknown fields, wrong types and out-of-range values are errors.

#include <string>

#include "trackstation/core/robot_profile.hpp"
#include "trackstation/formats/errors.hpp"

namespace ts::formats {

inline constexpr const char* kProfileFormat = "trackstation.robot_profile";
inline constexpr int kProfileVersion = 1;

core::RobotProfile load_profile_file(const std::string& path);
core::RobotProfile parse_profile_json(const std::string& json_text, const std::string& path);
/// The profile as JSON text (every field written), so defaults can be exported and edited.
std::string profile_to_json(const core::RobotProfile& profile);

}  // namespace ts::formats
