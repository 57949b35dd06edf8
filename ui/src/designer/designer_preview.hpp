#pragma once
// The designer's live preview (private to ts_ui): the reference path with equal axis scales,
// the feedforward v, omega and wheel speeds against time (run_plots.hpp's plots), the
// feasibility violations drawn on both (red) and listed, and a one-line summary.
//
// The two plots follow the shape of the room they get: side by side when it is wider than tall
// and wide enough for both, else stacked (a side dock); the plots use screen type sizes and as
// many ticks as their size leaves room for (run_plots.hpp's use_compact_style, fit_tick_counts).
//
// Thread: Qt main thread. Units: SI.

#include <QWidget>

#include "trackstation/ui/run_plots.hpp"

#include "trackstation/core/feasibility.hpp"
#include "trackstation/core/robot_profile.hpp"
#include "trackstation/core/trajectory.hpp"

class QCPCurve;
class QCustomPlot;
class QLabel;
class QSplitter;
class QTreeWidget;

namespace ts::ui::designer {

class Preview : public QWidget {
 public:
  explicit Preview(QWidget* parent = nullptr);
  /// Redraws everything for this trajectory and its report against `profile`.
  void show_trajectory(const core::Trajectory& trajectory, const core::FeasibilityReport& report,
                       const core::RobotProfile& profile);
  QCustomPlot* path_plot() const { return xy_; }
  QCustomPlot* timeline_plot() const { return timeline_; }
  QTreeWidget* violation_list() const { return list_; }
  /// The splitter holding the two plots ("designer_plots"): horizontal or vertical (stacked).
  QSplitter* plot_splitter() const { return plots_; }

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  void rescale_path();
  void orient_plots();
  void focus_on(double t_start_s, double t_end_s);
  void show_all();

  QCustomPlot* xy_;
  QCustomPlot* timeline_;
  QSplitter* plots_;
  QLabel* summary_;
  QTreeWidget* list_;
  double x_lo_{0}, x_hi_{1}, y_lo_{0}, y_hi_{1};  // what the path plot keeps in view [m]
  double t_lo_{0}, t_hi_{1};                      // the timeline's full range [s]
  TrajectoryPlotData data_;                       // what is drawn
  QCPCurve* focus_{nullptr};                      // the ring on the path (owned by the plot)
  QMetaObject::Connection fit_ticks_;             // timeline_'s beforeReplot -> fit_tick_counts
};

}  // namespace ts::ui::designer
