// The sampling of docs/protocol.md's upload worked example: the arc it describes, sampled by core and
// turned into wire samples by make_run_plan (what `trackstation run` uploads), gives exactly the table's
// binary32 values and wire bytes, its Ts and its hash. The bytes themselves are checked in ts_link_tests.
#include "protocol_doc.hpp"
#include "trackstation/core/trajectory.hpp"
#include "trackstation/link/station/run_procedure.hpp"
#include "trackstation/link/upload.hpp"

#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <string>

namespace ts::link::station {
namespace {

const std::string kDoc = TS_PROTOCOL_DOC;

TEST(ProtocolDocExample, MakeRunPlanSamplesTheArcAsTheTableSays) {
  // "An arc at v = 0.1 m/s, omega = 0.5 rad/s for 0.2 s from the pose (0, 0, 0), Ts = 100 ms".
  core::SegmentPath path;
  path.start = core::Pose{0.0, 0.0, 0.0};
  path.segments.push_back(core::Arc{0.1, 0.5, 0.2});
  const core::Trajectory trajectory = core::sample_segments(path, 0.1);
  ASSERT_TRUE(run_plan_problem(trajectory).isEmpty());
  const RunPlan plan = make_run_plan(trajectory, core::FixedGains{}, core::RobotLimits{}, path.start);

  const doc::Table hash = doc::read_table(kDoc, "example:upload-hash");
  ASSERT_EQ(hash.rows.size(), 1u) << hash.where;
  const std::string hash_at = doc::where(kDoc, hash.rows[0]);
  EXPECT_EQ(plan.sample_time_ms, doc::parse_integer(hash.rows[0].cells[0], hash_at)) << hash_at;
  EXPECT_EQ(trajectory_hash(plan.sample_time_ms, plan.samples),
            doc::parse_hex_u32(hash.rows[0].cells[2], hash_at))
      << hash_at;

  const doc::Table table = doc::read_table(kDoc, "example:upload-samples");
  ASSERT_EQ(table.rows.size(), plan.samples.size()) << table.where << ": floor(0.2 / 0.1) + 1 samples";
  ASSERT_EQ(trajectory.samples.size(), plan.samples.size());
  for (std::size_t k = 0; k < plan.samples.size(); ++k) {
    const doc::Row& row = table.rows[k];
    const std::string at = doc::where(kDoc, row);
    EXPECT_NEAR(trajectory.samples[k].t_s * 1000.0, static_cast<double>(doc::parse_integer(row.cells[1], at)),
                1e-9)
        << at << ": t_k = k * Ts";
    const TrajectorySampleWire& s = plan.samples[k];
    const float fields[] = {s.x_m, s.y_m, s.theta_rad, s.v_mps, s.omega_radps};
    for (std::size_t f = 0; f < 5; ++f)
      EXPECT_EQ(std::bit_cast<std::uint32_t>(fields[f]),
                std::bit_cast<std::uint32_t>(doc::parse_float(row.cells[2 + f], at)))
          << at << ": " << table.header[2 + f] << " sent " << fields[f] << ", table " << row.cells[2 + f];
    std::array<std::uint8_t, TrajectorySampleWire::kSize> wire{};
    s.encode(wire);
    EXPECT_EQ(std::vector<std::uint8_t>(wire.begin(), wire.end()), doc::parse_bytes(row.cells[7], at)) << at;
  }
}

}  // namespace
}  // namespace ts::link::station
