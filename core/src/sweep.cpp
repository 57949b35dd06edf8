#include "trackstation/core/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <random>
#include <set>
#include <stdexcept>
#include <thread>

namespace ts::core {

std::vector<double> axis_values(const SweepAxis& axis) {
  const std::string who = "--param " + axis.name + ": ";
  if (!std::isfinite(axis.from) || !std::isfinite(axis.to) || !std::isfinite(axis.step))
    throw std::invalid_argument(who + "FROM, TO and STEP must be finite");
  if (axis.to < axis.from) throw std::invalid_argument(who + "TO must not be below FROM");
  if (axis.from == axis.to) return {axis.from};
  if (!(axis.step > 0)) throw std::invalid_argument(who + "STEP must be > 0");
  const double n = std::floor((axis.to - axis.from) / axis.step + 1e-9);
  if (n + 1 > 100000) throw std::invalid_argument(who + "more than 100000 values");
  std::vector<double> values;
  for (long i = 0; i <= static_cast<long>(n); ++i)
    values.push_back(axis.from + static_cast<double>(i) * axis.step);
  return values;
}

bool shard_owns(const SweepShard& shard, std::size_t point) {
  if (shard.count == 0 || shard.index >= shard.count)
    throw std::invalid_argument("--shard: expected K/N with 0 <= K < N, got " + std::to_string(shard.index) +
                                "/" + std::to_string(shard.count));
  return point % shard.count == shard.index;
}

void check_sweep(const SweepSpec& spec) {
  const auto info = find_controller(spec.controller);
  if (!info) (void)make_controller(spec.controller);  // throws the registry's message
  if (spec.axes.empty()) throw std::invalid_argument("a sweep needs at least one --param");
  std::set<std::string> names;
  for (const SweepAxis& a : spec.axes) {
    bool known = false;
    for (const ControllerParameterSpec& p : info->parameters) known = known || p.name == a.name;
    if (!known) {
      std::string list;
      for (const ControllerParameterSpec& p : info->parameters)
        list += (list.empty() ? "" : ", ") + std::string(p.name);
      throw std::invalid_argument("--param " + a.name + ": not a parameter of " + spec.controller + " (" +
                                  list + ")");
    }
    if (!names.insert(a.name).second) throw std::invalid_argument("--param " + a.name + " given twice");
    if (spec.search == SweepSearch::kGrid) {
      (void)axis_values(a);
    } else if (!std::isfinite(a.from) || !std::isfinite(a.to) || a.to < a.from) {
      throw std::invalid_argument("--param " + a.name + ": FROM and TO must be finite, TO not below FROM");
    }
  }
  (void)metric_value(ComparisonMetrics{}, spec.metric);
  if (spec.search == SweepSearch::kRandom && (spec.random_samples == 0 || spec.random_samples > 1000000))
    throw std::invalid_argument("--random: expected 1..1000000 samples");
  if (spec.refine_rounds < 0 || spec.refine_rounds > 10)
    throw std::invalid_argument("--refine: expected 0..10 rounds");
  (void)shard_owns(spec.shard, 0);
  if (spec.shard.count > 1 && spec.refine_rounds > 0)
    throw std::invalid_argument("--refine cannot be used with --shard: refinement needs the global best");
}

namespace {

using Values = std::vector<double>;  // one value per axis, in spec.axes order

std::vector<Values> grid_of(const std::vector<std::vector<double>>& axes) {
  std::vector<Values> out{{}};
  for (const std::vector<double>& axis : axes) {
    std::vector<Values> next;
    next.reserve(out.size() * axis.size());
    for (const Values& v : out) {
      for (const double x : axis) {
        Values w = v;
        w.push_back(x);
        next.push_back(std::move(w));
      }
    }
    out = std::move(next);
  }
  return out;
}

/// Runs `points` (appending to result) on the pool; the slot of each is fixed before any run.
void evaluate(const ExperimentSetup& setup, const SweepSpec& spec, int round,
              const std::vector<Values>& points, const std::vector<std::size_t>& indices, unsigned threads,
              SweepResult& result, std::size_t& done, std::size_t total,
              const std::function<void(std::size_t, std::size_t)>& progress) {
  const std::size_t base = result.points.size();
  result.points.resize(base + points.size());
  std::atomic<std::size_t> next{0};
  std::mutex progress_mutex;
  const auto work = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= points.size()) return;
      SweepPoint& p = result.points[base + i];
      p.index = indices[i];
      p.round = round;
      ControllerParameters all = spec.fixed;
      for (std::size_t a = 0; a < spec.axes.size(); ++a) {
        p.parameters[spec.axes[a].name] = points[i][a];
        all[spec.axes[a].name] = points[i][a];
      }
      try {
        const auto controller = make_controller(spec.controller, all, setup.profile);
        const RunResult run = run_experiment(setup, *controller);
        p.metrics = comparison_metrics(run, setup);
        p.value = metric_value(p.metrics, spec.metric);
        p.ok = true;
      } catch (const std::exception& e) {  // a parameter out of range (invalid_argument), or worse
        p.ok = false;
        p.error = e.what();
      }
      if (progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        progress(++done, total);
      } else {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        ++done;
      }
    }
  };
  const unsigned n = std::max(1u, std::min<unsigned>(threads, static_cast<unsigned>(points.size())));
  std::vector<std::thread> pool;
  pool.reserve(n);
  for (unsigned t = 0; t < n; ++t) pool.emplace_back(work);
  for (std::thread& t : pool) t.join();
}

std::optional<std::size_t> best_of(const SweepResult& r) {
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    const SweepPoint& p = r.points[i];
    if (!p.ok || !std::isfinite(p.value)) continue;
    if (!best || p.value < r.points[*best].value) best = i;
  }
  return best;
}

}  // namespace

std::vector<std::vector<double>> sweep_points(const SweepSpec& spec) {
  check_sweep(spec);
  std::vector<Values> first;
  if (spec.search == SweepSearch::kGrid) {
    std::vector<std::vector<double>> axes;
    for (const SweepAxis& a : spec.axes) axes.push_back(axis_values(a));
    first = grid_of(axes);
  } else {
    std::mt19937_64 rng(spec.search_seed);
    for (std::size_t i = 0; i < spec.random_samples; ++i) {
      Values v;
      for (const SweepAxis& a : spec.axes) {
        // Drawn from the raw engine so the sequence does not depend on the library's distributions.
        const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // [0, 1)
        v.push_back(a.from + u * (a.to - a.from));
      }
      first.push_back(std::move(v));
    }
  }
  return first;
}

SweepResult run_sweep(const ExperimentSetup& setup, const SweepSpec& spec, unsigned threads,
                      const std::function<void(std::size_t, std::size_t)>& progress) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  const std::vector<Values> all = sweep_points(spec);
  std::vector<Values> first;
  std::vector<std::size_t> first_indices;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (!shard_owns(spec.shard, i)) continue;
    first.push_back(all[i]);
    first_indices.push_back(i);
  }
  // Each refinement round has at most 5^axes points (the centre is not run again).
  std::size_t per_round = 1;
  for (std::size_t a = 0; a < spec.axes.size(); ++a) per_round *= 5;
  std::size_t total = first.size() + static_cast<std::size_t>(spec.refine_rounds) * (per_round - 1);
  SweepResult result;
  result.sweep_points = all.size();
  std::size_t done = 0;
  evaluate(setup, spec, 0, first, first_indices, threads, result, done, total, progress);
  std::set<Values> seen(first.begin(), first.end());
  std::vector<double> steps;
  for (const SweepAxis& a : spec.axes) {
    const double range = a.to - a.from;
    steps.push_back(spec.search == SweepSearch::kGrid && a.step > 0 ? a.step : range / 4.0);
  }
  for (int round = 1; round <= spec.refine_rounds; ++round) {
    const auto best = best_of(result);
    if (!best) break;
    std::vector<std::vector<double>> local;
    for (std::size_t a = 0; a < spec.axes.size(); ++a) {
      const double centre = result.points[*best].parameters.at(spec.axes[a].name);
      const double h = steps[a] / 2.0;
      local.push_back(
          h > 0 ? std::vector<double>{centre - 2 * h, centre - h, centre, centre + h, centre + 2 * h}
                : std::vector<double>{centre});
      steps[a] = h;
    }
    std::vector<Values> next;
    std::vector<std::size_t> next_indices;
    for (Values& v : grid_of(local)) {
      if (!seen.insert(v).second) continue;
      next_indices.push_back(result.points.size() + next.size());
      next.push_back(std::move(v));
    }
    total = done + next.size() + static_cast<std::size_t>(spec.refine_rounds - round) * (per_round - 1);
    evaluate(setup, spec, round, next, next_indices, threads, result, done, total, progress);
  }
  result.best = best_of(result);
  return result;
}

}  // namespace ts::core
