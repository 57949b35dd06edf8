// The robot profile file.
#include <gtest/gtest.h>

#include "test_support.hpp"
#include "trackstation/formats/profile_file.hpp"

namespace ts::formats {
namespace {

using test::contains;
using test::expect_format_error;

const std::string kFile = "robot.json";

void expect_same(const core::RobotProfile& a, const core::RobotProfile& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.geometry.wheel_base_m, b.geometry.wheel_base_m);
  EXPECT_EQ(a.geometry.wheel_radius_m, b.geometry.wheel_radius_m);
  EXPECT_EQ(a.limits.max_wheel_speed_mps, b.limits.max_wheel_speed_mps);
  EXPECT_EQ(a.limits.max_wheel_accel_mps2, b.limits.max_wheel_accel_mps2);
  EXPECT_EQ(a.driver.kp_v_per_radps, b.driver.kp_v_per_radps);
  EXPECT_EQ(a.driver.ki_v_per_rad, b.driver.ki_v_per_rad);
  EXPECT_EQ(a.driver.kd_v_s_per_rad, b.driver.kd_v_s_per_rad);
  EXPECT_EQ(a.driver.inner_rate_hz, b.driver.inner_rate_hz);
  EXPECT_EQ(a.driver.supply_v, b.driver.supply_v);
  EXPECT_EQ(a.driver.motor_gain_radps_per_v, b.driver.motor_gain_radps_per_v);
  EXPECT_EQ(a.driver.motor_time_constant_s, b.driver.motor_time_constant_s);
  EXPECT_EQ(a.driver.gear_ratio, b.driver.gear_ratio);
  EXPECT_EQ(a.driver.speed_filter_time_constant_s, b.driver.speed_filter_time_constant_s);
  EXPECT_EQ(a.encoder.counts_per_motor_rev, b.encoder.counts_per_motor_rev);
  EXPECT_EQ(a.disturbances.encoder_noise_counts_std, b.disturbances.encoder_noise_counts_std);
  EXPECT_EQ(a.disturbances.wheel_slip_fraction, b.disturbances.wheel_slip_fraction);
  EXPECT_EQ(a.disturbances.wheel_slip_left_extra, b.disturbances.wheel_slip_left_extra);
  EXPECT_EQ(a.disturbances.slip_start_s, b.disturbances.slip_start_s);
  EXPECT_EQ(a.disturbances.slip_end_s, b.disturbances.slip_end_s);
}

std::string doc(const std::string& members) {
  return R"({"format": "trackstation.robot_profile", "version": 1)" +
         (members.empty() ? "" : ", " + members) + "}";
}

FormatError error_of(const std::string& json) {
  return expect_format_error([&] { parse_profile_json(json, kFile); });
}

TEST(ProfileFile, EverythingOptional) {
  expect_same(parse_profile_json(doc(""), kFile), core::RobotProfile{});
}

TEST(ProfileFile, PartialGroupKeepsOtherDefaults) {
  const core::RobotProfile p = parse_profile_json(
      doc(R"("geometry": {"wheel_base_m": 0.5}, "encoder": {"counts_per_motor_rev": 4096})"), kFile);
  core::RobotProfile expected;
  expected.geometry.wheel_base_m = 0.5;
  expected.encoder.counts_per_motor_rev = 4096;
  expect_same(p, expected);
}

TEST(ProfileFile, RoundTripDefaults) {
  const std::string text = profile_to_json(core::RobotProfile{});
  expect_same(parse_profile_json(text, kFile), core::RobotProfile{});
}

TEST(ProfileFile, RoundTripEveryFieldChanged) {
  core::RobotProfile p;
  p.name = "odd \"robot\" \\ with\ttabs";
  p.geometry = {0.123456789012345, 0.0654321};
  p.limits = {0.75, 1.25};
  p.driver.kp_v_per_radps = 4.5;
  p.driver.ki_v_per_rad = 9.25;
  p.driver.kd_v_s_per_rad = 0.01;
  p.driver.inner_rate_hz = 2000;
  p.driver.supply_v = 12.6;
  p.driver.motor_gain_radps_per_v = 0.1 + 0.2;  // not exactly representable in short decimal
  p.driver.motor_time_constant_s = 0.3;
  p.driver.gear_ratio = 19.2;
  p.driver.speed_filter_time_constant_s = 0.002;
  p.encoder.counts_per_motor_rev = 1024;
  p.disturbances = {1.5, 0.05, 0.02, 10.0, 20.0};
  const std::string text = profile_to_json(p);
  for (const char* key : {"\"wheel_base_m\"", "\"max_wheel_accel_mps2\"", "\"speed_filter_time_constant_s\"",
                          "\"counts_per_motor_rev\"", "\"slip_end_s\"",
                          "\"format\": \"trackstation.robot_profile\"", "\"version\": 1"}) {
    EXPECT_TRUE(contains(text, key)) << key << " missing from\n" << text;
  }
  expect_same(parse_profile_json(text, kFile), p);
}

TEST(ProfileFile, LoadFromFile) {
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  const std::string path = test::write_file(dir, "r.json", doc(R"("name": "r2")"));
  EXPECT_EQ(load_profile_file(path).name, "r2");
  const auto e = expect_format_error([&] { load_profile_file(path + ".missing"); });
  EXPECT_ERROR_AT(e, "", "cannot open file");
}

TEST(ProfileFileErrors, FormatVersionAndSyntax) {
  EXPECT_ERROR_AT(error_of(R"({"format": "trackstation.trajectory", "version": 1})"), "$.format",
                  "expected 'trackstation.robot_profile'");
  EXPECT_ERROR_AT(error_of(R"({"format": "trackstation.robot_profile", "version": 3})"), "$.version",
                  "unsupported version 3 (this build reads 1)");
  EXPECT_ERROR_AT(error_of(R"({"format": "trackstation.robot_profile"})"), "$.version",
                  "missing required field");
  const auto e = error_of("{\"format\": \"trackstation.robot_profile\",\n \"version\": 1,\n}");
  EXPECT_TRUE(contains(e.where(), "line 3, column ")) << e.where();  // the trailing comma's '}'
  EXPECT_TRUE(contains(e.reason(), "not valid JSON")) << e.reason();
}

TEST(ProfileFileErrors, Fields) {
  EXPECT_ERROR_AT(error_of(doc(R"("geometry": {"wheel_base_m": 0})")), "$.geometry.wheel_base_m",
                  "must be > 0 (got 0)");
  EXPECT_ERROR_AT(error_of(doc(R"("geometry": {"wheel_radius_m": -0.08})")), "$.geometry.wheel_radius_m",
                  "must be > 0");
  EXPECT_ERROR_AT(error_of(doc(R"("geometry": {"wheel_base": 0.4})")), "$.geometry.wheel_base",
                  "unknown field 'wheel_base' (accepted: wheel_base_m, wheel_radius_m)");
  EXPECT_ERROR_AT(error_of(doc(R"("geometry": [0.4])")), "$.geometry", "expected an object, got an array");
  EXPECT_ERROR_AT(error_of(doc(R"("limits": {"max_wheel_speed_mps": "0.6"})")),
                  "$.limits.max_wheel_speed_mps", "expected a number, got a string");
  EXPECT_ERROR_AT(error_of(doc(R"("limits": {"max_wheel_accel_mps2": 0})")), "$.limits.max_wheel_accel_mps2",
                  "must be > 0");
  EXPECT_ERROR_AT(error_of(doc(R"("driver": {"kp_v_per_radps": -1})")), "$.driver.kp_v_per_radps",
                  "must be >= 0");
  EXPECT_ERROR_AT(error_of(doc(R"("driver": {"kp_v_per_radps": 0, "ki_v_per_rad": 0})")), "$.driver",
                  "all zero");
  EXPECT_ERROR_AT(error_of(doc(R"("driver": {"supply_v": 0})")), "$.driver.supply_v", "must be > 0");
  EXPECT_ERROR_AT(error_of(doc(R"("driver": {"inner_rate_hz": -1000})")), "$.driver.inner_rate_hz",
                  "must be > 0");
  EXPECT_ERROR_AT(error_of(doc(R"("driver": {"motor_time_constant_s": 0})")),
                  "$.driver.motor_time_constant_s", "must be > 0");
  EXPECT_ERROR_AT(error_of(doc(R"("driver": {"gear_ratio": 0})")), "$.driver.gear_ratio", "must be > 0");
  EXPECT_ERROR_AT(error_of(doc(R"("encoder": {"counts_per_motor_rev": 0})")),
                  "$.encoder.counts_per_motor_rev", "must be in [1, 2147483647]");
  EXPECT_ERROR_AT(error_of(doc(R"("encoder": {"counts_per_motor_rev": 2000.5})")),
                  "$.encoder.counts_per_motor_rev", "expected a whole number");
  EXPECT_ERROR_AT(error_of(doc(R"("encoder": {"counts_per_motor_rev": 1e12})")),
                  "$.encoder.counts_per_motor_rev", "must be in [1, ");
  EXPECT_ERROR_AT(error_of(doc(R"("disturbances": {"wheel_slip_fraction": 1})")),
                  "$.disturbances.wheel_slip_fraction", "must be in [0, 1) (got 1)");
  EXPECT_ERROR_AT(error_of(doc(R"("disturbances": {"wheel_slip_left_extra": -0.1})")),
                  "$.disturbances.wheel_slip_left_extra", "must be in [0, 1)");
  EXPECT_ERROR_AT(
      error_of(doc(R"("disturbances": {"wheel_slip_fraction": 0.6, "wheel_slip_left_extra": 0.5})")),
      "$.disturbances.wheel_slip_left_extra", "must be < 1");
  EXPECT_ERROR_AT(error_of(doc(R"("disturbances": {"encoder_noise_counts_std": -1})")),
                  "$.disturbances.encoder_noise_counts_std", "must be >= 0");
  EXPECT_ERROR_AT(error_of(doc(R"("disturbances": {"slip_start_s": 10, "slip_end_s": 5})")),
                  "$.disturbances.slip_end_s", "must be >= slip_start_s (10), got 5");
  EXPECT_ERROR_AT(error_of(doc(R"("name": "")")), "$.name", "must not be empty");
  EXPECT_ERROR_AT(error_of(doc(R"("name": 1)")), "$.name", "expected a string");
  EXPECT_ERROR_AT(error_of(doc(R"("motor": {})")), "$.motor", "unknown field 'motor'");
}

}  // namespace
}  // namespace ts::formats
