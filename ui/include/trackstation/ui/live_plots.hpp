#pragma once
// Live plots of a run (QCustomPlot): the XY path with the reference, the robot's path and a robot
// glyph at the cursor time (equal axis scales kept on resize and zoom); v and omega against time
// (reference from the trajectory's feedforward, commanded from telemetry, measured from the wheel
// speeds, Eqs. 3-4); e1, e2, e3 against time. One time cursor is shared by all plots, follow mode
// keeps the time axes on the newest sample, and each plot exports to PNG or SVG.
//
// Acquisition never waits on drawing: append() only stores the sample in a TelemetryBuffer; a UI
// timer (30 Hz) replots when something changed, with every time series decimated to the plot's
// pixel width (exact min/max per pixel column) and the XY path reduced to half a pixel.
//
// Interaction: time plots zoom (wheel) and pan (drag) along time, the value axis follows the
// visible data (Ctrl+wheel or Ctrl+drag set it by hand, until "Reset view"); a click or a drag on
// the cursor line sets the cursor; Left/Right step it by one sample, Home/End go to the ends. The
// XY plot zooms and pans with both axes at the same scale. Right click: Follow, Reset view,
// Export....
//
// Thread: Qt main thread only. Units: seconds, metres, radians (axis labels say so).

#include <cstdint>
#include <unordered_set>
#include <utility>
#include <vector>

#include <QPointer>
#include <QString>
#include <QTimer>
#include <QWidget>

#include "trackstation/core/robot_profile.hpp"
#include "trackstation/core/trajectory.hpp"
#include "trackstation/link/messages.hpp"
#include "trackstation/ui/telemetry_buffer.hpp"

class QCustomPlot;
class QCPAxisRect;
class QCPCurve;
class QCPGraph;
class QCPItemStraightLine;
class QCPItemText;
class QCPAbstractItem;
class QCPLegend;
class QCPTextElement;
class QToolButton;
class QLabel;
class QMouseEvent;
class QWheelEvent;

namespace ts::ui {

class LivePlots : public QWidget {
  Q_OBJECT

 public:
  explicit LivePlots(QWidget* parent = nullptr);
  ~LivePlots() override;

  /// Wheel base for the measured v and omega (recomputes the stored samples).
  void set_robot_profile(const core::RobotProfile& profile);
  /// Reference path (XY), reference v and omega (time plots), segment starts (marks on all plots).
  void set_reference(const core::Trajectory& trajectory);
  void clear_reference();
  /// Cheap: buffered; drawn on the UI timer. Samples must come in time order (see TelemetryBuffer).
  void append(const link::TelemetrySample& sample);
  void append_many(const std::vector<link::TelemetrySample>& samples);  // replay / log loading
  /// Drops the telemetry and the cursor; keeps the reference, the events, follow mode and any zoom
  /// (a replay's seek clears and refills). A new run: clear(), set_events(), reset_view() if wanted.
  void clear();
  /// Vertical markers with a label on the time plots (run start, stop, faults...), times in s.
  /// Labels that would overlap at the current zoom (the same time, or closer than a label's width)
  /// are stacked in rows under each other, the earlier above.
  void set_events(std::vector<std::pair<double, QString>> events_s);

  /// Shared time cursor on all time plots, and the robot glyph on XY at the sample nearest t.
  /// NaN: no cursor; the glyph shows the newest sample.
  void set_cursor_time(double t_s);
  double cursor_time() const { return cursor_t_s_; }

  /// Follow: the time axes show the last follow_window_s() seconds up to the newest sample (a
  /// wheel zoom changes the window; a drag turns follow off).
  void set_follow(bool on);
  bool follow() const { return follow_; }
  void set_follow_window_s(double window_s);
  double follow_window_s() const { return follow_window_s_; }

  /// Back to the automatic view: time axes over all data (or the follow window), value axes on the
  /// visible data, XY fitted to the paths.
  void reset_view();

  /// Writes one plot ("xy", "velocity", "errors") at its current size (at least 400 x 300) to
  /// `path`, PNG or SVG by the extension; false with *error saying what and where on failure.
  bool export_plot(const QString& which, const QString& path, QString* error);
  /// Replots whatever changed now (the timer does it otherwise). For tests and the benchmark.
  void replot_now();
  /// Replots all three plots, changed or not (benchmark).
  void replot_all();
  /// "xy", "velocity", "errors"; nullptr for another name. For tests.
  QCustomPlot* plot(const QString& which);

  const TelemetryBuffer& buffer() const { return buffer_; }
  /// Position of the robot glyph (the sample at the cursor, or the newest): x, y [m], heading [rad].
  /// False when there is no sample.
  bool glyph_pose(double* x_m, double* y_m, double* theta_rad) const;

 signals:
  void cursor_time_changed(double t_s);  // the user clicked, dragged or stepped on a time plot
  void follow_changed(bool on);          // the user (or set_follow) switched follow mode

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;
  void changeEvent(QEvent* event) override;

 private:
  struct TimeSeries {
    QCPGraph* graph{nullptr};
    TelemetryBuffer::Column column{};
    int line_style{0};   // QCPGraph::LineStyle when drawn undecimated
    QString short_name;  // in the cursor's readout
  };
  struct TimeRect {
    QCustomPlot* plot{nullptr};
    QCPAxisRect* rect{nullptr};
    std::vector<TimeSeries> series;
    QCPGraph* reference{nullptr};  // reference v or omega (from the trajectory), or null
    int reference_row{-1};         // 0: v, 1: omega (the readout's reference value), -1: none
    double min_span{0.05};         // smallest automatic value range
    bool auto_value{true};         // value axis follows the visible data
    QCPItemStraightLine* cursor{nullptr};
    QCPItemText* cursor_label{nullptr};      // "t = 12.34 s", top rect of each plot only
    std::vector<QCPAbstractItem*> marks;     // segment and event lines and labels
    std::vector<QCPItemText*> event_labels;  // the event labels among the marks, in time order
  };

  void build_xy();
  void build_time_plot(QCustomPlot* plot, const QString& title, const std::vector<QString>& y_labels,
                       const std::vector<double>& min_spans);
  void apply_theme();
  void on_tick();
  void refresh_time_data();
  void refresh_value_ranges();
  void refresh_xy();
  void update_time_range();
  void set_time_range(double lower, double upper);
  void rebuild_marks();
  /// Rows for the event labels so that none overlaps another at the axes' current pixel scale.
  void stack_event_labels();
  void update_cursor_items();
  QString cursor_readout(const TimeRect& r) const;
  void on_time_range_changed(QCustomPlot* source, double lower, double upper);
  void on_xy_range_changed();
  void show_context_menu(QCustomPlot* plot, const QPoint& pos);
  void time_mouse_press(QCustomPlot* plot, QMouseEvent* event);
  void time_mouse_move(QCustomPlot* plot, QMouseEvent* event);
  void time_mouse_release(QCustomPlot* plot, QMouseEvent* event);
  void time_wheel(QCustomPlot* plot, QWheelEvent* event);
  void user_set_cursor(double t_s);
  QCPAxisRect* time_rect_at(QCustomPlot* plot, const QPointF& pos) const;
  std::pair<double, double> data_time_range() const;
  void mark_all_dirty();

  TelemetryBuffer buffer_;
  QCustomPlot* xy_{nullptr};
  QCustomPlot* velocity_{nullptr};
  QCustomPlot* errors_{nullptr};
  std::vector<TimeRect> time_rects_;  // v, omega, (e1, e2), e3
  QToolButton* follow_button_{nullptr};
  QLabel* status_{nullptr};
  QTimer timer_;

  // XY items.
  QCPCurve* ref_path_{nullptr};
  QCPCurve* robot_path_{nullptr};
  QCPCurve* glyph_{nullptr};
  QCPGraph* glyph_legend_{nullptr};  // legend entry of the glyph (no data)
  QCPGraph* ref_point_{nullptr};     // the reference at the glyph's time
  QCPGraph* segment_dots_{nullptr};
  QCPGraph* start_dot_{nullptr};
  QCPLegend* xy_legend_{nullptr};

  // Reference trajectory.
  bool has_reference_{false};
  std::vector<double> ref_t_s_, ref_x_m_, ref_y_m_, ref_v_mps_, ref_w_radps_;
  std::vector<core::SegmentSpan> segments_;
  double ref_x_lo_{0}, ref_x_hi_{0}, ref_y_lo_{0}, ref_y_hi_{0};

  std::vector<std::pair<double, QString>> events_;

  // View state.
  bool follow_{true};
  double follow_window_s_{30.0};
  bool time_manual_{false};  // the user zoomed or panned the time axes (follow off)
  double time_lower_s_{0}, time_upper_s_{1};
  bool xy_manual_{false};  // the user zoomed or panned the XY plot
  double xy_cx_m_{0}, xy_cy_m_{0}, xy_m_per_px_{0.01};
  double cursor_t_s_;
  bool updating_{false};  // set while this class changes axis ranges itself

  // Mouse state on the time plots.
  QPointer<QCustomPlot> press_plot_;
  QPointF press_pos_;
  bool dragging_cursor_{false};
  bool drag_turned_follow_off_{false};

  // What changed since the last replot.
  std::uint64_t drawn_revision_{~std::uint64_t{0}};
  bool time_dirty_{true}, xy_dirty_{true}, marks_dirty_{true};
  // XY path reduction (incremental, extend_path): per path the samples consumed, the last sample
  // considered, whether the line is broken, the pixel cells covered; the tolerance used and the
  // buffer generation seen.
  struct PathReducer {
    std::size_t done{0};
    bool has_last{false}, broken{false};
    double last_x{0}, last_y{0};
    std::unordered_set<std::uint64_t> cells;
  };
  void extend_path(QCPCurve* curve, TelemetryBuffer::Column cx, TelemetryBuffer::Column cy, PathReducer& r);
  PathReducer robot_reducer_, ref_reducer_;
  double path_tol_m_{0};
  std::uint64_t path_generation_{~std::uint64_t{0}};

  // Scratch for decimation (kept to avoid allocating on every frame).
  std::vector<double> keys_, values_;
};

}  // namespace ts::ui
