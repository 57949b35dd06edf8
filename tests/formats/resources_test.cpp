// Every file under resources/ loads, and the paper's paths come out as the paper describes.
#include <gtest/gtest.h>

#include <QDir>

#include <cmath>
#include <numbers>

#include "test_support.hpp"
#include "trackstation/formats/profile_file.hpp"
#include "trackstation/formats/trajectory_file.hpp"

namespace ts::formats {
namespace {

using test::kResources;
constexpr double kPi = std::numbers::pi;

std::string trajectory_path(const std::string& name) {
  return kResources + "/trajectories/" + name;
}

TEST(Resources, EveryTrajectoryLoadsAndSamples) {
  const QDir dir(QString::fromStdString(kResources + "/trajectories"));
  const QStringList files = dir.entryList({"*.json"}, QDir::Files, QDir::Name);
  ASSERT_GE(files.size(), 6);
  for (const QString& file : files) {
    SCOPED_TRACE(file.toStdString());
    TrajectoryFile f;
    ASSERT_NO_THROW(f = load_trajectory_file(dir.filePath(file).toStdString()));
    EXPECT_FALSE(f.name.empty());
    EXPECT_FALSE(f.description.empty());
    EXPECT_GT(f.trajectory.samples.size(), 100u);
    EXPECT_TRUE(f.trajectory.robot_initial.has_value());
    for (const auto& s : f.trajectory.samples) {
      ASSERT_TRUE(std::isfinite(s.x_m) && std::isfinite(s.y_m) && std::isfinite(s.theta_rad) &&
                  std::isfinite(s.v_mps) && std::isfinite(s.omega_radps))
          << "t = " << s.t_s;
    }
    EXPECT_NEAR(f.trajectory.samples[1].t_s - f.trajectory.samples[0].t_s, f.sample_time_s, 1e-12);
  }
}

TEST(Resources, PaperSquare) {
  const TrajectoryFile f = load_trajectory_file(trajectory_path("paper_square.json"));
  const auto& s = f.trajectory.samples;
  ASSERT_EQ(s.size(), 801u);
  EXPECT_DOUBLE_EQ(f.sample_time_s, 0.1);
  EXPECT_NEAR(s.back().t_s, 80.0, 1e-9);
  ASSERT_TRUE(f.trajectory.robot_initial.has_value());
  EXPECT_DOUBLE_EQ(f.trajectory.robot_initial->y_m, -0.5);
  EXPECT_NEAR(s[200].t_s, 20.0, 1e-9);
  EXPECT_NEAR(s[200].theta_rad, kPi / 2, 1e-9);  // the heading change is already in the t = 20 s sample
  EXPECT_NEAR(s[200].x_m, 2.0, 1e-9);
  EXPECT_NEAR(s[200].y_m, 0.0, 1e-9);
  EXPECT_NEAR(s[199].theta_rad, 0.0, 1e-12);
  EXPECT_NEAR(s[400].x_m, 2.0, 1e-9);
  EXPECT_NEAR(s[400].y_m, 2.0, 1e-9);
  EXPECT_NEAR(s[600].x_m, 0.0, 1e-9);
  EXPECT_NEAR(s[600].y_m, 2.0, 1e-9);
  EXPECT_NEAR(s[800].x_m, 0.0, 1e-9);
  EXPECT_NEAR(s[800].y_m, 0.0, 1e-9);
  for (const auto& r : s) {
    EXPECT_NEAR(r.v_mps, 0.1, 1e-12);
    EXPECT_NEAR(r.omega_radps, 0.0, 1e-12);
  }
}

TEST(Resources, PaperArcs) {
  const TrajectoryFile f = load_trajectory_file(trajectory_path("paper_arcs.json"));
  const auto& s = f.trajectory.samples;
  ASSERT_EQ(s.size(), 473u);
  EXPECT_NEAR(s.back().t_s, 47.2, 1e-9);
  EXPECT_NEAR(s.front().theta_rad, -0.2, 1e-12);
  EXPECT_NEAR(s[100].omega_radps, 0.025, 1e-12);  // t = 10
  EXPECT_NEAR(s[200].omega_radps, 0.30, 1e-12);   // t = 20
  EXPECT_NEAR(s[300].omega_radps, -0.14, 1e-12);  // t = 30
  EXPECT_NEAR(s[400].omega_radps, 0.287, 1e-12);  // t = 40
  // theta at the end: -0.2 + 0.025*15 + 0.30*12 - 0.14*9 + 0.287*11.2
  EXPECT_NEAR(s.back().theta_rad, -0.2 + 0.375 + 3.6 - 1.26 + 0.287 * 11.2, 1e-9);
  for (const auto& r : s) EXPECT_NEAR(r.v_mps, 0.2, 1e-12);
}

TEST(Resources, FigureEight) {
  const TrajectoryFile f = load_trajectory_file(trajectory_path("figure_eight.json"));
  const auto& s = f.trajectory.samples;
  EXPECT_NEAR(s.back().t_s, 62.8, 1e-9);
  EXPECT_NEAR(s.front().x_m, 0.0, 1e-12);
  EXPECT_NEAR(s.front().y_m, 0.0, 1e-12);
  EXPECT_NEAR(s.front().theta_rad, kPi / 4, 1e-12);
  EXPECT_NEAR(s.back().x_m, 0.0, 0.02);  // one full lap
}

TEST(Resources, ReverseExamplesDriveBackwards) {
  for (const char* name : {"reverse_parking.json", "circle_reverse.json"}) {
    SCOPED_TRACE(name);
    const TrajectoryFile f = load_trajectory_file(trajectory_path(name));
    for (const auto& r : f.trajectory.samples) EXPECT_LT(r.v_mps, 0.0) << "t = " << r.t_s;
  }
  const TrajectoryFile park = load_trajectory_file(trajectory_path("reverse_parking.json"));
  const auto& end = park.trajectory.samples.back();
  // 1 m back along -x, a quarter circle of radius 0.5 m backwards, 0.5 m back along -y.
  EXPECT_NEAR(end.theta_rad, kPi / 2, 1e-9);
  EXPECT_NEAR(end.x_m, -1.5, 0.02);
  EXPECT_NEAR(end.y_m, -1.0, 0.02);
}

TEST(Resources, TableExampleMatchesItsEllipse) {
  const TrajectoryFile f = load_trajectory_file(trajectory_path("table_ellipse.json"));
  const auto& s = f.trajectory.samples;
  ASSERT_EQ(s.size(), 801u);
  const double w = 2 * kPi / 80;
  const auto& mid = s[400];  // t = 40: (-1, 0), heading -pi/2 + ... (moving towards -y)
  EXPECT_NEAR(mid.x_m, std::cos(w * 40), 1e-6);
  EXPECT_NEAR(mid.y_m, 0.6 * std::sin(w * 40), 1e-6);
  EXPECT_NEAR(mid.v_mps, w * std::hypot(std::sin(w * 40), 0.6 * std::cos(w * 40)), 1e-6);
}

TEST(Resources, PaperRobotProfileIsTheDefaults) {
  const std::string path = kResources + "/profiles/paper_robot.json";
  const core::RobotProfile p = load_profile_file(path);
  const core::RobotProfile d;
  // The resource is exactly what the exporter writes for the defaults: every field, every default.
  QFile file(QString::fromStdString(path));
  ASSERT_TRUE(file.open(QIODevice::ReadOnly));
  EXPECT_EQ(file.readAll().toStdString(), profile_to_json(d));
  EXPECT_EQ(p.name, d.name);
  EXPECT_EQ(p.geometry.wheel_base_m, 0.4);
  EXPECT_EQ(p.geometry.wheel_radius_m, 0.08);
  EXPECT_EQ(p.driver.kp_v_per_radps, 5.0);
  EXPECT_EQ(p.driver.ki_v_per_rad, 10.0);
  EXPECT_EQ(p.driver.supply_v, 24.0);
  EXPECT_EQ(p.encoder.counts_per_motor_rev, 2000);
  EXPECT_EQ(p.counts_per_wheel_rev(), d.counts_per_wheel_rev());
}

}  // namespace
}  // namespace ts::formats
