#pragma once
// Gain sweeps (`trackstation sweep`, docs/cli.md): a grid (or a seeded random search) over some of
// a law's parameters, each point one run_experiment() of the same setup (trajectory, plant, seed,
// scenarios), optionally refined around the best point; spread over a pool of std::threads.
//
// Deterministic: the points and their order depend only on the spec (the random search draws them
// from search_seed before any run), every run uses the setup's seed, and each result lands in its
// point's slot, so the result is the same for any thread count.
//
// Thread: run_sweep() blocks the caller; `progress` is called from the worker threads, one call at
// a time (under a mutex), after each finished point.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "trackstation/core/controller_registry.hpp"
#include "trackstation/core/experiment.hpp"

namespace ts::core {

/// FROM:TO:STEP of one parameter (inclusive of TO within 1e-9 of a step); the random search uses
/// [FROM, TO] only.
struct SweepAxis {
  std::string name;
  double from{0}, to{0}, step{0};
};
/// The axis' values. Throws std::invalid_argument (naming the axis) for non-finite numbers, TO < FROM,
/// a step <= 0 (unless FROM == TO), or more than 100000 values.
std::vector<double> axis_values(const SweepAxis& axis);

enum class SweepSearch { kGrid, kRandom };

/// Shard `index` of `count` (`--shard K/N`): a share of the first round's points, so that shards run
/// on separate machines together run exactly the unsharded sweep's points with the same seeds.
struct SweepShard {
  std::size_t index{0};
  std::size_t count{1};  // 1: the whole sweep
};
/// Whether `shard` owns the sweep's point number `point` (its slot in the unsharded sweep): every
/// count-th point from index, so each shard gets points from every part of the grid. Every point has
/// exactly one owner among the shards 0..count-1. Throws std::invalid_argument unless index < count.
bool shard_owns(const SweepShard& shard, std::size_t point);

struct SweepSpec {
  std::string controller{"linear"};
  ControllerParameters fixed;  // parameters held constant (the swept ones override them)
  std::vector<SweepAxis> axes;
  std::string metric{"rms_position_error_m"};  // minimised
  SweepSearch search{SweepSearch::kGrid};
  std::size_t random_samples{100};  // random search: points drawn uniformly in the axes' [from, to]
  std::uint64_t search_seed{1};
  int refine_rounds{0};  // each round: a 5-point-per-axis grid of half the last step around the best
  SweepShard shard;      // refine_rounds must be 0 when count > 1 (refinement needs the global best)
};

struct SweepPoint {
  std::size_t index{0};             // the point's slot in the unsharded sweep
  int round{0};                     // 0: the grid or random search, 1..: refinements
  ControllerParameters parameters;  // the swept parameters only
  bool ok{false};
  std::string error;  // why the point could not run (a parameter out of range)
  ComparisonMetrics metrics;
  double value{0};  // the spec's metric
};

struct SweepResult {
  std::vector<SweepPoint> points;   // a shard: only its own points, in index order
  std::size_t sweep_points{0};      // the points of the whole (unsharded) first round
  std::optional<std::size_t> best;  // lowest finite metric; ties: the first point
  std::size_t runs() const { return points.size(); }
};

/// Checks the spec (law, axis names against the law's parameters, metric, sizes) without running.
/// Throws std::invalid_argument.
void check_sweep(const SweepSpec& spec);

/// The first round's points in slot order (grid: the first axis varies slowest; random: as drawn),
/// one value per axis in spec.axes order.
std::vector<std::vector<double>> sweep_points(const SweepSpec& spec);

/// Runs the sweep (a shard: only the points it owns) on `threads` workers (0:
/// std::thread::hardware_concurrency()).
SweepResult run_sweep(const ExperimentSetup& setup, const SweepSpec& spec, unsigned threads,
                      const std::function<void(std::size_t done, std::size_t total)>& progress = {});

}  // namespace ts::core
