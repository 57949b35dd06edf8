#include "trackstation/ui/run_plots.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

#include <qcustomplot.h>

#include "plot_style.hpp"
#include "run_plot_parts.hpp"
#include "trackstation/core/kinematics.hpp"

namespace ts::ui {

using namespace run_parts;  // the run plots are drawn with their parts

// ---------------------------------------------------------------------------------------------

RunPlotData make_run_plot_data(const core::RunResult& result, std::string trajectory_name,
                               std::string settings_label) {
  RunPlotData d;
  d.trajectory_name = std::move(trajectory_name);
  d.settings_label = std::move(settings_label);
  d.segments = result.segments;
  const std::size_t n = result.samples.size();
  for (auto* v : {&d.t_s, &d.x_ref_m, &d.y_ref_m, &d.theta_ref_rad, &d.v_ref_mps, &d.omega_ref_radps, &d.x_m,
                  &d.y_m, &d.theta_rad, &d.x_true_m, &d.y_true_m, &d.theta_true_rad, &d.v_cmd_mps,
                  &d.omega_cmd_radps, &d.v_meas_mps, &d.omega_meas_radps, &d.e1_m, &d.e2_m, &d.e3_rad}) {
    v->reserve(n);
  }
  const auto reference_and_pose = [&] {
    for (const core::RunSample& s : result.samples) {
      d.t_s.push_back(s.reference.t_s);
      d.x_ref_m.push_back(s.reference.x_m);
      d.y_ref_m.push_back(s.reference.y_m);
      d.theta_ref_rad.push_back(s.reference.theta_rad);
      d.v_ref_mps.push_back(s.reference.v_mps);
      d.omega_ref_radps.push_back(s.reference.omega_radps);
      d.x_m.push_back(s.pose.x_m);
      d.y_m.push_back(s.pose.y_m);
      d.theta_rad.push_back(s.pose.theta_rad);
    }
  };
  const auto the_rest = [&] {
    for (const core::RunSample& s : result.samples) {
      d.x_true_m.push_back(s.true_pose.x_m);
      d.y_true_m.push_back(s.true_pose.y_m);
      d.theta_true_rad.push_back(s.true_pose.theta_rad);
      d.v_cmd_mps.push_back(s.control.command.v_mps);
      d.omega_cmd_radps.push_back(s.control.command.omega_radps);
      d.v_meas_mps.push_back(s.measured.v_mps);
      d.omega_meas_radps.push_back(s.measured.omega_radps);
      d.e1_m.push_back(s.control.error.e1_m);
      d.e2_m.push_back(s.control.error.e2_m);
      d.e3_rad.push_back(s.control.error.e3_rad);
      if (std::hypot(s.true_pose.x_m - s.pose.x_m, s.true_pose.y_m - s.pose.y_m) > 1e-9)
        d.has_distinct_truth = true;
    }
  };
  // A long run (an hour: 19 columns of 360,000): half the columns on a second thread (the capacity
  // is reserved: the loops do not allocate, nothing can throw).
  if (n >= 100'000) {
    std::thread other(the_rest);
    reference_and_pose();
    other.join();
  } else {
    reference_and_pose();
    the_rest();
  }
  return d;
}

TrajectoryPlotData make_trajectory_plot_data(const core::Trajectory& trajectory,
                                             const core::DriveGeometry& geometry,
                                             const core::RobotLimits& limits, std::string settings_label) {
  TrajectoryPlotData d;
  d.trajectory_name = trajectory.name;
  d.settings_label = std::move(settings_label);
  d.segments = trajectory.segments;
  d.max_wheel_speed_mps = limits.max_wheel_speed_mps;
  for (const core::ReferenceSample& s : trajectory.samples) {
    d.t_s.push_back(s.t_s);
    d.x_m.push_back(s.x_m);
    d.y_m.push_back(s.y_m);
    d.theta_rad.push_back(s.theta_rad);
    d.v_mps.push_back(s.v_mps);
    d.omega_radps.push_back(s.omega_radps);
    const core::WheelSpeeds w =
        core::wheel_speeds_from_body(core::BodyVelocity{s.v_mps, s.omega_radps}, geometry.wheel_base_m);
    d.wheel_left_mps.push_back(w.left_mps);
    d.wheel_right_mps.push_back(w.right_mps);
  }
  return d;
}

// ---------------------------------------------------------------------------------------------

void apply_equal_scale(QCustomPlot& plot, double x_min, double x_max, double y_min, double y_max) {
  QCPAxisRect* rect = plot.axisRect(0);
  if (rect == nullptr) return;
  if (!(x_max > x_min)) {
    x_min -= 0.5;
    x_max += 0.5;
  }
  if (!(y_max > y_min)) {
    y_min -= 0.5;
    y_max += 0.5;
  }
  const double margin = 0.06 * std::max(x_max - x_min, y_max - y_min);
  x_min -= margin;
  x_max += margin;
  y_min -= margin;
  y_max += margin;
  const double cx = 0.5 * (x_min + x_max), cy = 0.5 * (y_min + y_max);
  plot.setViewport(plot.rect());  // a hidden widget gets no resize event
  // The tick labels' widths depend on the ranges and move the axis rect's edges: a few passes
  // converge to a pixel.
  // Layout only (no drawing): the same phases as QCustomPlot::updateLayout; one replot at the end.
  for (int pass = 0; pass < 4; ++pass) {
    for (auto phase :
         {QCPLayoutElement::upPreparation, QCPLayoutElement::upMargins, QCPLayoutElement::upLayout})
      plot.plotLayout()->update(phase);
    const double w_px = std::max(1, rect->width());
    const double h_px = std::max(1, rect->height());
    const double m_per_px = std::max((x_max - x_min) / w_px, (y_max - y_min) / h_px);
    rect->axis(QCPAxis::atBottom)->setRange(cx - 0.5 * m_per_px * w_px, cx + 0.5 * m_per_px * w_px);
    rect->axis(QCPAxis::atLeft)->setRange(cy - 0.5 * m_per_px * h_px, cy + 0.5 * m_per_px * h_px);
  }
  plot.replot();
}

namespace {

/// Half a pixel in metres for a path plot whose data spans the box: a lower bound of the equal
/// scale's metres per pixel (the axis rect is smaller than the plot), so at most half a pixel.
double half_pixel_m(const QCustomPlot& plot, double x_lo, double x_hi, double y_lo, double y_hi) {
  const double w = std::max(1, plot.width()), h = std::max(1, plot.height());
  const double m_per_px = std::max((x_hi - x_lo) / w, (y_hi - y_lo) / h);
  return std::isfinite(m_per_px) ? 0.5 * m_per_px : 0.0;
}

}  // namespace

void configure_xy_plot(QCustomPlot& plot, const RunPlotData& data) {
  QCPLayoutGrid* body = reset_plot(plot, title_text("XY path", data.trajectory_name, data.settings_label));
  QCPAxisRect* rect = xy_axis_rect(plot, body);
  QCPLegend* legend = side_legend(plot, body);

  auto [x_lo, x_hi] = min_max({&data.x_ref_m, &data.x_m, &data.x_true_m});
  auto [y_lo, y_hi] = min_max({&data.y_ref_m, &data.y_m, &data.y_true_m});
  const double tol = half_pixel_m(plot, x_lo, x_hi, y_lo, y_hi);
  const std::vector<std::size_t> starts = segment_start_indices(data.t_s, data.segments);

  QCPCurve* ref = add_curve(rect, data.x_ref_m, data.y_ref_m, QStringLiteral("reference"),
                            pen(kReferenceColor, 1.6, Qt::DashLine), tol, starts);
  ref->addToLegend(legend);
  QCPCurve* robot =
      add_curve(rect, data.x_m, data.y_m,
                data.has_distinct_truth ? QStringLiteral("robot (odometry)") : QStringLiteral("robot"),
                pen(kRobotColor, 2.0), tol, starts);
  robot->addToLegend(legend);
  if (data.has_distinct_truth) {
    QCPCurve* truth = add_curve(rect, data.x_true_m, data.y_true_m, QStringLiteral("robot (true)"),
                                pen(kTruthColor, 1.4, Qt::DashDotLine), tol, starts);
    truth->addToLegend(legend);
  }
  add_path_markers(rect, legend, data.t_s, data.x_ref_m, data.y_ref_m, data.segments);

  if (data.size() > 0) {
    auto* ref_start =
        add_markers(rect, {data.x_ref_m.front()}, {data.y_ref_m.front()}, QStringLiteral("reference start"),
                    QCPScatterStyle(QCPScatterStyle::ssSquare, kReferenceColor, Qt::white, 9));
    ref_start->addToLegend(legend);
    auto* robot_start =
        add_markers(rect, {data.x_m.front()}, {data.y_m.front()}, QStringLiteral("robot start"),
                    QCPScatterStyle(QCPScatterStyle::ssCircle, kRobotColor, Qt::white, 10));
    robot_start->addToLegend(legend);
    const double length = 0.07 * std::max({x_hi - x_lo, y_hi - y_lo, 0.1});
    add_heading_arrow(plot, rect, data.x_ref_m.back(), data.y_ref_m.back(), data.theta_ref_rad.back(), length,
                      kReferenceColor);
    add_heading_arrow(plot, rect, data.x_m.back(), data.y_m.back(), data.theta_rad.back(), length,
                      kRobotColor);
    include_arrow_tip(x_lo, x_hi, y_lo, y_hi, data.x_ref_m.back(), data.y_ref_m.back(),
                      data.theta_ref_rad.back(), length);
    include_arrow_tip(x_lo, x_hi, y_lo, y_hi, data.x_m.back(), data.y_m.back(), data.theta_rad.back(),
                      length);
  }
  add_side_note(plot, body, QStringLiteral("arrows: heading at the end"));
  apply_equal_scale(plot, x_lo, x_hi, y_lo, y_hi);
}

void configure_velocity_plot(QCustomPlot& plot, const RunPlotData& data) {
  QCPLayoutGrid* body = reset_plot(plot, title_text("Velocities", data.trajectory_name, data.settings_label));
  const QCPRange tr = time_range(data.t_s);
  auto rects =
      stacked_time_rects(plot, body, {QStringLiteral("v [m/s]"), QStringLiteral("\u03c9 [rad/s]")}, tr);
  struct Row {
    const std::vector<double>* ref;
    const std::vector<double>* cmd;
    const std::vector<double>* meas;
    const char* sym;
  };
  const Row rows[2] = {{&data.v_ref_mps, &data.v_cmd_mps, &data.v_meas_mps, "v"},
                       {&data.omega_ref_radps, &data.omega_cmd_radps, &data.omega_meas_radps, "\u03c9"}};
  for (int i = 0; i < 2; ++i) {
    QCPAxisRect* rect = rects[static_cast<std::size_t>(i)];
    const QString sym = QString::fromUtf8(rows[i].sym);
    QCPLegend* legend = inset_legend(plot, rect, Qt::AlignTop | Qt::AlignRight);
    // Measured: averaged over the interval before each sample (step to the right); commands are
    // held over the interval after (step to the left).
    add_graph(plot, rect, data.t_s, *rows[i].meas, "measured " + sym, pen(kMeasuredColor, 3.2),
              QCPGraph::lsStepRight)
        ->addToLegend(legend);
    add_graph(plot, rect, data.t_s, *rows[i].cmd, "commanded " + sym, pen(kCommandColor, 1.4),
              QCPGraph::lsStepLeft)
        ->addToLegend(legend);
    add_graph(plot, rect, data.t_s, *rows[i].ref, "reference " + sym + "\u1d63",
              pen(kReferenceColor, 1.6, Qt::DashLine), QCPGraph::lsStepLeft)
        ->addToLegend(legend);
    rect->axis(QCPAxis::atLeft)
        ->setRange(padded_range(min_max({rows[i].ref, rows[i].cmd, rows[i].meas}), 0.05));
    add_segment_lines(plot, rect, data.segments, tr.lower);
  }
  plot.setViewport(plot.rect());
  plot.replot();
}

void configure_error_plot(QCustomPlot& plot, const RunPlotData& data) {
  QCPLayoutGrid* body =
      reset_plot(plot, title_text("Tracking error", data.trajectory_name, data.settings_label));
  const QCPRange tr = time_range(data.t_s);
  auto rects = stacked_time_rects(
      plot, body, {QStringLiteral("e\u2081, e\u2082 [m]"), QStringLiteral("e\u2083 [rad]")}, tr);
  QCPLegend* top = inset_legend(plot, rects[0], Qt::AlignTop | Qt::AlignRight);
  add_graph(plot, rects[0], data.t_s, data.e1_m, QStringLiteral("e\u2081 (along the robot)"),
            pen(kE1Color, 1.8))
      ->addToLegend(top);
  add_graph(plot, rects[0], data.t_s, data.e2_m, QStringLiteral("e\u2082 (lateral)"), pen(kE2Color, 1.8))
      ->addToLegend(top);
  rects[0]->axis(QCPAxis::atLeft)->setRange(padded_range(min_max({&data.e1_m, &data.e2_m}), 0.02));
  QCPLegend* bottom = inset_legend(plot, rects[1], Qt::AlignTop | Qt::AlignRight);
  add_graph(plot, rects[1], data.t_s, data.e3_rad, QStringLiteral("e\u2083 (heading)"), pen(kE3Color, 1.8))
      ->addToLegend(bottom);
  rects[1]->axis(QCPAxis::atLeft)->setRange(padded_range(min_max({&data.e3_rad}), 0.02));
  for (QCPAxisRect* rect : rects) add_segment_lines(plot, rect, data.segments, tr.lower);
  plot.setViewport(plot.rect());
  plot.replot();
}

void configure_reference_xy_plot(QCustomPlot& plot, const TrajectoryPlotData& data) {
  QCPLayoutGrid* body =
      reset_plot(plot, title_text("Reference path", data.trajectory_name, data.settings_label));
  QCPAxisRect* rect = xy_axis_rect(plot, body);
  QCPLegend* legend = side_legend(plot, body);
  auto [x_lo, x_hi] = min_max({&data.x_m});
  auto [y_lo, y_hi] = min_max({&data.y_m});
  add_curve(rect, data.x_m, data.y_m, QStringLiteral("reference"), pen(kReferenceColor, 1.8),
            half_pixel_m(plot, x_lo, x_hi, y_lo, y_hi), segment_start_indices(data.t_s, data.segments))
      ->addToLegend(legend);
  add_path_markers(rect, legend, data.t_s, data.x_m, data.y_m, data.segments);
  if (data.size() > 0) {
    add_markers(rect, {data.x_m.front()}, {data.y_m.front()}, QStringLiteral("start"),
                QCPScatterStyle(QCPScatterStyle::ssSquare, kReferenceColor, Qt::white, 9))
        ->addToLegend(legend);
    const double length = 0.07 * std::max({x_hi - x_lo, y_hi - y_lo, 0.1});
    add_heading_arrow(plot, rect, data.x_m.back(), data.y_m.back(), data.theta_rad.back(), length,
                      kRobotColor);
    include_arrow_tip(x_lo, x_hi, y_lo, y_hi, data.x_m.back(), data.y_m.back(), data.theta_rad.back(),
                      length);
  }
  add_side_note(plot, body, QStringLiteral("arrow: heading at the end"));
  apply_equal_scale(plot, x_lo, x_hi, y_lo, y_hi);
}

void configure_feedforward_plot(QCustomPlot& plot, const TrajectoryPlotData& data) {
  QCPLayoutGrid* body =
      reset_plot(plot, title_text("Feedforward", data.trajectory_name, data.settings_label));
  const QCPRange tr = time_range(data.t_s);
  auto rects = stacked_time_rects(plot, body,
                                  {QStringLiteral("v\u1d63 [m/s]"), QStringLiteral("\u03c9\u1d63 [rad/s]"),
                                   QStringLiteral("wheel [m/s]")},
                                  tr);
  add_graph(plot, rects[0], data.t_s, data.v_mps, QStringLiteral("v\u1d63"), pen(kRobotColor, 1.8),
            QCPGraph::lsStepLeft);
  rects[0]->axis(QCPAxis::atLeft)->setRange(padded_range(min_max({&data.v_mps}), 0.05));
  add_graph(plot, rects[1], data.t_s, data.omega_radps, QStringLiteral("\u03c9\u1d63"), pen(kRobotColor, 1.8),
            QCPGraph::lsStepLeft);
  rects[1]->axis(QCPAxis::atLeft)->setRange(padded_range(min_max({&data.omega_radps}), 0.05));
  // The wheel legend in one line under the time axis (inside the small wheel rect it hid the data).
  QCPLegend* legend = new_legend(plot);
  legend->setBrush(Qt::NoBrush);
  legend->setBorderPen(Qt::NoPen);
  legend->setFillOrder(QCPLayoutGrid::foColumnsFirst);
  legend->setWrap(3);
  legend->setIconSize(18, 10);
  legend->setColumnSpacing(10);
  legend->setMargins(QMargins(4, 0, 4, 2));
  legend->setFont(QFont(kFontFamily, 9));
  auto* legend_row = new QCPLayoutGrid;
  body->addElement(static_cast<int>(rects.size()), 0, legend_row);
  legend_row->addElement(0, 0, legend);
  legend_row->setMargins(QMargins(0, 0, 0, 0));
  legend->setLayer("legend");
  body->setRowStretchFactor(static_cast<int>(rects.size()), 0.001);
  add_graph(plot, rects[2], data.t_s, data.wheel_left_mps, QStringLiteral("left wheel"), pen(kE2Color, 1.8),
            QCPGraph::lsStepLeft)
      ->addToLegend(legend);
  add_graph(plot, rects[2], data.t_s, data.wheel_right_mps, QStringLiteral("right wheel"), pen(kE3Color, 1.8),
            QCPGraph::lsStepLeft)
      ->addToLegend(legend);
  auto wheel_mm = min_max({&data.wheel_left_mps, &data.wheel_right_mps});
  if (data.max_wheel_speed_mps > 0 && data.size() > 0) {
    const double lim = data.max_wheel_speed_mps;
    const std::vector<double> t2 = {tr.lower, tr.upper};
    add_graph(plot, rects[2], t2, {lim, lim}, QStringLiteral("limit \u00b1%1").arg(lim),
              pen(kLimitColor, 1.2, Qt::DashLine))
        ->addToLegend(legend);
    add_graph(plot, rects[2], t2, {-lim, -lim}, QString(), pen(kLimitColor, 1.2, Qt::DashLine));
    wheel_mm.first = std::min(wheel_mm.first, -lim);
    wheel_mm.second = std::max(wheel_mm.second, lim);
  }
  rects[2]->axis(QCPAxis::atLeft)->setRange(padded_range(wheel_mm, 0.05));
  // As many columns as fit the plot's width (the designer's preview is narrow), before each replot.
  QObject::connect(&plot, &QCustomPlot::beforeReplot, legend, [p = &plot, legend] {
    for (int wrap = legend->itemCount(); wrap >= 1; --wrap) {
      legend->setWrap(wrap);
      legend->setFillOrder(QCPLayoutGrid::foColumnsFirst, true);
      if (legend->minimumOuterSizeHint().width() <= p->viewport().width()) break;
    }
  });
  for (QCPAxisRect* rect : rects) add_segment_lines(plot, rect, data.segments, tr.lower);
  plot.setViewport(plot.rect());
  plot.replot();
}

}  // namespace ts::ui
