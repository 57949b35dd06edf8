// core::ArcPose and core::ArcOdometry against integrate_exact and core::Odometry, arc for arc; and
// core::ArcPosePair against two ArcPoses, bit for bit.

#include "trackstation/core/arc_pose.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "trackstation/core/odometry.hpp"

namespace ts::core {
namespace {

struct Worst {
  double position_m = 0;
  double heading_rad = 0;
  void add(const Pose& a, const Pose& b) {
    position_m = std::max(position_m, std::hypot(a.x_m - b.x_m, a.y_m - b.y_m));
    heading_rad = std::max(heading_rad, std::abs(a.theta_rad - b.theta_rad));
  }
};

/// `arcs` arcs of length up to max_ds and turn up to max_dtheta (uniform, both signs) from `start`, on
/// both ArcPose and integrate_exact; the largest difference over the run.
Worst follow(const Pose& start, int arcs, double max_ds, double max_dtheta, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ds(-max_ds, max_ds), dtheta(-max_dtheta, max_dtheta);
  ArcPose carried(start);
  Pose exact = start;
  Worst worst;
  for (int i = 0; i < arcs; ++i) {
    const double s = ds(rng), t = dtheta(rng);
    carried.advance(s, t);
    exact = integrate_exact(exact, BodyVelocity{s, t}, 1.0);
    worst.add(carried.pose(), exact);
  }
  return worst;
}

TEST(ArcPose, FollowsIntegrateExactOverManyShortArcs) {
  // The plant's arcs: 1 ms at up to 0.6 m/s and 3 rad/s, 200 s, far from the origin and heading.
  const Worst w = follow(Pose{120.0, -80.0, 40.0}, 200000, 6e-4, 3e-3, 1);
  std::printf("ArcPose vs integrate_exact over 200000 arcs: %.3g m, %.3g rad\n", w.position_m, w.heading_rad);
  EXPECT_EQ(w.heading_rad, 0.0);  // theta is summed as integrate_exact sums it
  EXPECT_LT(w.position_m, 1e-13);
}

TEST(ArcPose, CarriedHeadingDoesNotDriftOverLongTurns) {
  // A million arcs all turning the same way: the carried cosine and sine are recomputed every
  // kResyncArcs arcs, so the error stays that of a few arcs and does not grow with the run.
  ArcPose carried(Pose{});
  Pose exact{};
  Worst w;
  for (int i = 0; i < 1000000; ++i) {
    carried.advance(1e-3, 2.9e-3);
    exact = integrate_exact(exact, BodyVelocity{1e-3, 2.9e-3}, 1.0);
    w.add(carried.pose(), exact);
  }
  std::printf("ArcPose vs integrate_exact over 1e6 turning arcs: %.3g m\n", w.position_m);
  EXPECT_EQ(w.heading_rad, 0.0);
  EXPECT_LT(w.position_m, 1e-12);
}

TEST(ArcPose, LargeTurnsTakeIntegrateExactsPath) {
  ArcPose carried(Pose{1.0, 2.0, 0.5});
  Pose exact{1.0, 2.0, 0.5};
  const double turns[] = {0.05, -0.3, 1.5, 0.01, -2.0, 0.049};
  for (const double t : turns) {
    carried.advance(0.2, t);
    exact = integrate_exact(exact, BodyVelocity{0.2, t}, 1.0);
    if (std::abs(t) >= ArcPose::kMaxCarriedTurnRad) {
      EXPECT_EQ(carried.pose().x_m, exact.x_m) << t;
      EXPECT_EQ(carried.pose().y_m, exact.y_m) << t;
    }
    EXPECT_NEAR(carried.pose().x_m, exact.x_m, 1e-15) << t;
    EXPECT_NEAR(carried.pose().y_m, exact.y_m, 1e-15) << t;
    EXPECT_EQ(carried.pose().theta_rad, exact.theta_rad) << t;
  }
}

TEST(ArcPose, ResetStartsAtThePose) {
  ArcPose carried(Pose{});
  for (int i = 0; i < 10; ++i) carried.advance(1e-3, 1e-3);
  carried.reset(Pose{3.0, 4.0, -1.0});
  carried.advance(0.0, 0.0);
  EXPECT_EQ(carried.pose().x_m, 3.0);
  EXPECT_EQ(carried.pose().y_m, 4.0);
  EXPECT_EQ(carried.pose().theta_rad, -1.0);
  carried.advance(1e-3, 0.0);  // straight on along the new heading
  EXPECT_NEAR(carried.pose().x_m, 3.0 + 1e-3 * std::cos(-1.0), 1e-17);
  EXPECT_NEAR(carried.pose().y_m, 4.0 + 1e-3 * std::sin(-1.0), 1e-17);
}

TEST(ArcOdometry, AgreesWithOdometryOnTheSameCounts) {
  const DriveGeometry g{0.4, 0.08};
  Odometry reference(g, 60000.0);
  ArcOdometry carried(g, 60000.0);
  EXPECT_EQ(carried.metres_per_count(), reference.metres_per_count());
  const Pose start{0.5, -0.5, 0.3};
  reference.reset(start);
  carried.reset(start);
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> counts(-80, 80);
  Worst w;
  for (int i = 0; i < 100000; ++i) {
    const double l = counts(rng), r = counts(rng);
    reference.update(l, r);
    carried.update(l, r);
    w.add(carried.pose(), reference.pose());
  }
  EXPECT_EQ(w.heading_rad, 0.0);
  EXPECT_LT(w.position_m, 1e-13);
}

void expect_same_pose(const Pose& pair, const Pose& alone, int arc, const char* lane) {
  ASSERT_EQ(pair.x_m, alone.x_m) << lane << " arc " << arc;
  ASSERT_EQ(pair.y_m, alone.y_m) << lane << " arc " << arc;
  ASSERT_EQ(pair.theta_rad, alone.theta_rad) << lane << " arc " << arc;
}

/// `arcs` arcs from random wheel travel on an ArcPosePair and on two ArcPoses by themselves; the pair's
/// poses stored and compared every `store_every` arcs. turn_m sets how far the wheels' travel differs
/// (large values give large turns).
void expect_pair_is_two_poses(ArcPose a, ArcPose b, int arcs, double travel_m, double turn_m, int store_every,
                              std::uint64_t seed) {
  constexpr double kBaseA = 0.4, kBaseB = 0.37;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> travel(-travel_m, travel_m), turn(-turn_m, turn_m);
  ArcPose pair_a = a, pair_b = b;
  for (int done = 0; done < arcs;) {
    ArcPosePair pair(pair_a, pair_b, kBaseA, kBaseB);
    for (int i = 0; i < store_every && done < arcs; ++i, ++done) {
      const double la = travel(rng), lb = travel(rng);
      const double ra = la + turn(rng), rb = lb + turn(rng);
      pair.advance(ArcPosePair::Pair{la, lb}, ArcPosePair::Pair{ra, rb});
      a.advance((la + ra) / 2.0, (ra - la) / kBaseA);
      b.advance((lb + rb) / 2.0, (rb - lb) / kBaseB);
    }
    pair.store();
    expect_same_pose(pair_a.pose(), a.pose(), done, "a");
    expect_same_pose(pair_b.pose(), b.pose(), done, "b");
    if (::testing::Test::HasFatalFailure()) return;
  }
}

TEST(ArcPosePair, IsTwoArcPosesBitForBit) {
  expect_pair_is_two_poses(ArcPose(Pose{0.5, -0.5, 0.3}), ArcPose(Pose{0.5, -0.5, 0.3}), 100000, 1e-3, 1e-4,
                           100, 1);
}

TEST(ArcPosePair, IsTwoArcPosesWhenTheirRecomputationsFallOnDifferentArcs) {
  // b has carried 13 arcs more than a: its recomputations come 13 arcs sooner.
  ArcPose b(Pose{-1.0, 2.0, 3.0});
  for (int i = 0; i < 13; ++i) b.advance(1e-3, 1e-3);
  expect_pair_is_two_poses(ArcPose(Pose{0.5, -0.5, 0.3}), b, 20000, 1e-3, 2e-4, 77, 2);
}

TEST(ArcPosePair, IsTwoArcPosesWithLargeTurnsInEitherLane) {
  // Turns up to 0.1 / 0.37 rad: about one arc in three takes integrate_exact's path in one lane or both.
  expect_pair_is_two_poses(ArcPose(Pose{}), ArcPose(Pose{0.1, 0.2, -2.0}), 20000, 0.05, 0.1, 31, 3);
}

TEST(ArcPosePair, IsTwoArcPosesArcByArc) {
  // store() after every arc: the carried count and the recomputation limit are kept across stores.
  expect_pair_is_two_poses(ArcPose(Pose{}), ArcPose(Pose{}), 2000, 1e-3, 1e-4, 1, 4);
  expect_pair_is_two_poses(ArcPose(Pose{}), ArcPose(Pose{}), 2000, 1e-3, 1e-4, 5, 5);
}

TEST(ArcPosePair, NonFiniteTravelTakesEachPosesOwnPath) {
  ArcPose a(Pose{}), b(Pose{}), alone_a(Pose{}), alone_b(Pose{});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  {
    ArcPosePair pair(a, b, 0.4, 0.4);
    pair.advance(ArcPosePair::Pair{1e-3, 1e-3}, ArcPosePair::Pair{1e-3, 1.1e-3});
    pair.advance(ArcPosePair::Pair{1e-3, nan}, ArcPosePair::Pair{1e-3, 1e-3});
    pair.store();
  }
  alone_a.advance((1e-3 + 1e-3) / 2.0, 0.0);
  alone_b.advance((1e-3 + 1.1e-3) / 2.0, (1.1e-3 - 1e-3) / 0.4);
  alone_a.advance((1e-3 + 1e-3) / 2.0, 0.0);
  alone_b.advance(nan, nan);
  expect_same_pose(a.pose(), alone_a.pose(), 2, "a");
  EXPECT_TRUE(std::isnan(b.pose().x_m));
  EXPECT_TRUE(std::isnan(alone_b.pose().x_m));
}

}  // namespace
}  // namespace ts::core
