// The designer's live preview: run_plots' reference plots plus the feasibility highlights.
#include "designer_preview.hpp"

#include <QEvent>
#include <QFontMetricsF>
#include <QHeaderView>
#include <QLabel>
#include <QSplitter>
#include <QTreeWidget>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

#include <qcustomplot.h>

#include "trackstation/core/angles.hpp"
#include "trackstation/ui/run_plots.hpp"

namespace ts::ui::designer {

namespace {

const QColor kViolationColor(214, 39, 40);

QString num(double value, int precision = 3) {
  return QString::number(value, 'g', precision);
}

const char* unit_of(core::LimitKind kind) {
  return kind == core::LimitKind::kLeftWheelSpeed || kind == core::LimitKind::kRightWheelSpeed ? "m/s"
                                                                                               : "m/s\u00b2";
}

QString describe(core::LimitKind kind) {
  switch (kind) {
    case core::LimitKind::kLeftWheelSpeed:
      return QStringLiteral("left wheel speed");
    case core::LimitKind::kRightWheelSpeed:
      return QStringLiteral("right wheel speed");
    case core::LimitKind::kLeftWheelAccel:
      return QStringLiteral("left wheel acceleration");
    case core::LimitKind::kRightWheelAccel:
      return QStringLiteral("right wheel acceleration");
  }
  return QString();
}

}  // namespace

Preview::Preview(QWidget* parent) : QWidget(parent) {
  xy_ = new QCustomPlot;
  xy_->setObjectName(QStringLiteral("designer_path_plot"));
  // Minimum sizes at the compact type sizes: the path's square with its legend, the three time
  // rects with two legible ticks each.
  xy_->setMinimumSize(220, 180);
  xy_->installEventFilter(this);
  timeline_ = new QCustomPlot;
  timeline_->setObjectName(QStringLiteral("designer_timeline_plot"));
  timeline_->setMinimumSize(220, 290);

  summary_ = new QLabel;
  summary_->setObjectName(QStringLiteral("designer_summary"));
  summary_->setWordWrap(true);
  summary_->setTextFormat(Qt::RichText);

  list_ = new QTreeWidget;
  list_->setObjectName(QStringLiteral("designer_violations"));
  list_->setRootIsDecorated(false);
  list_->setAlternatingRowColors(true);
  list_->setUniformRowHeights(true);
  list_->setHeaderLabels({tr("Outside the robot's limits"), tr("from [s]"), tr("to [s]"), tr("peak"),
                          tr("limit"), tr("excess")});
  list_->header()->setStretchLastSection(false);
  list_->header()->setSectionResizeMode(0, QHeaderView::Stretch);
  for (int c = 1; c < 6; ++c) list_->header()->setSectionResizeMode(c, QHeaderView::ResizeToContents);
  list_->setMinimumHeight(72);
  QObject::connect(list_, &QTreeWidget::currentItemChanged, this, [this](QTreeWidgetItem* item) {
    if (item != nullptr && item->data(0, Qt::UserRole).isValid()) {
      focus_on(item->data(0, Qt::UserRole).toDouble(), item->data(0, Qt::UserRole + 1).toDouble());
    }
  });
  QObject::connect(xy_, &QCustomPlot::mouseDoubleClick, this, [this] { show_all(); });
  QObject::connect(timeline_, &QCustomPlot::mouseDoubleClick, this, [this] { show_all(); });

  plots_ = new QSplitter(Qt::Horizontal);
  plots_->setObjectName(QStringLiteral("designer_plots"));
  plots_->addWidget(xy_);
  plots_->addWidget(timeline_);
  plots_->setStretchFactor(0, 1);
  plots_->setStretchFactor(1, 1);
  plots_->setChildrenCollapsible(false);
  plots_->installEventFilter(this);

  auto* bottom = new QWidget;
  auto* bottom_layout = new QVBoxLayout(bottom);
  bottom_layout->setContentsMargins(0, 0, 0, 0);
  bottom_layout->addWidget(summary_);
  bottom_layout->addWidget(list_, 1);

  auto* split = new QSplitter(Qt::Vertical);
  split->addWidget(plots_);
  split->addWidget(bottom);
  split->setStretchFactor(0, 4);
  split->setStretchFactor(1, 1);
  split->setChildrenCollapsible(false);

  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(split);
  orient_plots();
}

bool Preview::eventFilter(QObject* watched, QEvent* event) {
  if (event->type() == QEvent::Resize) {
    if (watched == xy_) rescale_path();
    if (watched == plots_) orient_plots();
  }
  return QWidget::eventFilter(watched, event);
}

void Preview::orient_plots() {
  // The splitter's own minimum is one plot's in the direction it may turn, so a narrow room turns
  // it (stacked) instead of widening the dock to two plots; stacked, it needs both plots' heights.
  const QSize room = plots_->size();
  const QSize xy_min = xy_->minimumSize(), timeline_min = timeline_->minimumSize();
  const int side_by_side_w = xy_min.width() + timeline_min.width() + plots_->handleWidth();
  const bool stacked = room.height() > room.width() || room.width() < side_by_side_w;
  plots_->setOrientation(stacked ? Qt::Vertical : Qt::Horizontal);
  const int min_w = std::max(xy_min.width(), timeline_min.width());
  plots_->setMinimumSize(min_w, stacked ? xy_min.height() + timeline_min.height() + plots_->handleWidth()
                                        : std::max(xy_min.height(), timeline_min.height()));
}

void Preview::rescale_path() {
  if (xy_->axisRectCount() == 0) return;
  // The legend where it leaves the larger square for the path: beside it takes about nine lines
  // of width, below it about three and a half lines of height.
  const double line_px = QFontMetricsF(QFont(QStringLiteral("DejaVu Sans"), 8)).lineSpacing();
  const double w = xy_->width(), h = xy_->height();
  set_xy_legend_below(*xy_, std::min(w - 9 * line_px, h) < std::min(w, h - 3.5 * line_px));
  // The ticks for the equal-scale ranges at this size; the ranges again for those ticks' labels.
  apply_equal_scale(*xy_, x_lo_, x_hi_, y_lo_, y_hi_);
  fit_tick_counts(*xy_);
  apply_equal_scale(*xy_, x_lo_, x_hi_, y_lo_, y_hi_);
}

void Preview::focus_on(double t_start_s, double t_end_s) {
  // The timeline: the interval with as much again on either side (at least 2 s).
  const double pad = std::max(2.0, t_end_s - t_start_s);
  if (timeline_->axisRectCount() > 0) {
    timeline_->axisRect(0)->axis(QCPAxis::atBottom)->setRange(t_start_s - pad, t_end_s + pad);
    timeline_->replot();
  }
  // The path: a ring where it starts.
  if (focus_ != nullptr) {
    xy_->removePlottable(focus_);
    focus_ = nullptr;
  }
  QCPAxisRect* rect = xy_->axisRect(0);
  if (rect == nullptr || data_.size() == 0) return;
  const auto it = std::lower_bound(data_.t_s.begin(), data_.t_s.end(), t_start_s - 1e-9);
  const std::size_t i =
      std::min<std::size_t>(static_cast<std::size_t>(it - data_.t_s.begin()), data_.size() - 1);
  focus_ = new QCPCurve(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
  focus_->setName(QStringLiteral("focus"));
  focus_->setData(QVector<double>{data_.x_m[i]}, QVector<double>{data_.y_m[i]});
  focus_->setLineStyle(QCPCurve::lsNone);
  focus_->setScatterStyle(
      QCPScatterStyle(QCPScatterStyle::ssCircle, QPen(kViolationColor, 2.5), Qt::NoBrush, 18));
  focus_->setSelectable(QCP::stNone);
  xy_->replot();
}

void Preview::show_all() {
  if (timeline_->axisRectCount() > 0) {
    timeline_->axisRect(0)->axis(QCPAxis::atBottom)->setRange(t_lo_, t_hi_);
    timeline_->replot();
  }
  rescale_path();
}

void Preview::show_trajectory(const core::Trajectory& trajectory, const core::FeasibilityReport& report,
                              const core::RobotProfile& profile) {
  // Short titles: the designer shows the name itself, the summary line names the profile.
  const QString settings = QStringLiteral("Ts = %1 s").arg(num(trajectory.sample_time_s));
  TrajectoryPlotData plot_data =
      make_trajectory_plot_data(trajectory, profile.geometry, profile.limits, settings.toStdString());
  plot_data.trajectory_name.clear();

  // What the path plot keeps in view: the path, and room for the heading arrow at its end.
  if (plot_data.size() > 0) {
    const auto [xl, xh] = std::minmax_element(plot_data.x_m.begin(), plot_data.x_m.end());
    const auto [yl, yh] = std::minmax_element(plot_data.y_m.begin(), plot_data.y_m.end());
    x_lo_ = *xl;
    x_hi_ = *xh;
    y_lo_ = *yl;
    y_hi_ = *yh;
    const double arrow = 0.07 * std::max({x_hi_ - x_lo_, y_hi_ - y_lo_, 0.1});
    const double tip_x = plot_data.x_m.back() + arrow * std::cos(plot_data.theta_rad.back());
    const double tip_y = plot_data.y_m.back() + arrow * std::sin(plot_data.theta_rad.back());
    x_lo_ = std::min(x_lo_, tip_x);
    x_hi_ = std::max(x_hi_, tip_x);
    y_lo_ = std::min(y_lo_, tip_y);
    y_hi_ = std::max(y_hi_, tip_y);
  }

  configure_reference_xy_plot(*xy_, plot_data);
  configure_feedforward_plot(*timeline_, plot_data);
  use_compact_style(*xy_);
  use_compact_style(*timeline_);
  // The ticks for the size before every replot, after the legend's own fitting (a beforeReplot
  // slot that configure_feedforward_plot connects, and which changes the rects' heights).
  QObject::disconnect(fit_ticks_);
  fit_ticks_ =
      QObject::connect(timeline_, &QCustomPlot::beforeReplot, this, [this] { fit_tick_counts(*timeline_); });
  focus_ = nullptr;  // cleared with the plot
  // Explore: the path drags and zooms both ways, the time axes (linked) horizontally.
  xy_->setInteractions(QCP::iRangeDrag | QCP::iRangeZoom);
  timeline_->setInteractions(QCP::iRangeDrag | QCP::iRangeZoom);
  for (QCPAxisRect* rect : timeline_->axisRects()) {
    rect->setRangeDrag(Qt::Horizontal);
    rect->setRangeZoom(Qt::Horizontal);
  }
  if (timeline_->axisRectCount() > 0) {
    const QCPRange full = timeline_->axisRect(0)->axis(QCPAxis::atBottom)->range();
    t_lo_ = full.lower;
    t_hi_ = full.upper;
  }

  // Violations: thick red under the path, red bands on every time axis.
  QCPAxisRect* path_rect = xy_->axisRect(0);
  const double half_ts = 0.5 * trajectory.sample_time_s;
  for (const core::Violation& v : report.violations) {
    QVector<double> vx, vy;
    for (std::size_t i = 0; i < plot_data.size(); ++i) {
      if (plot_data.t_s[i] >= v.t_start_s - 1e-9 && plot_data.t_s[i] <= v.t_end_s + 1e-9) {
        vx.push_back(plot_data.x_m[i]);
        vy.push_back(plot_data.y_m[i]);
      }
    }
    if (path_rect != nullptr && !vx.isEmpty()) {
      auto* curve = new QCPCurve(path_rect->axis(QCPAxis::atBottom), path_rect->axis(QCPAxis::atLeft));
      curve->setName(QStringLiteral("violation"));
      curve->setData(vx, vy);
      QColor c = kViolationColor;
      c.setAlpha(150);
      curve->setPen(QPen(c, 6, Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin));
      if (vx.size() == 1) curve->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssDisc, c, c, 9));
      curve->setSelectable(QCP::stNone);
    }
    for (QCPAxisRect* rect : timeline_->axisRects()) {
      auto* band = new QCPItemRect(timeline_);
      band->setClipAxisRect(rect);
      for (QCPItemPosition* p : {band->topLeft, band->bottomRight}) {
        p->setAxes(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
        p->setAxisRect(rect);
        p->setTypeX(QCPItemPosition::ptPlotCoords);
        p->setTypeY(QCPItemPosition::ptAxisRectRatio);
      }
      band->topLeft->setCoords(v.t_start_s - half_ts, 0.0);
      band->bottomRight->setCoords(v.t_end_s + half_ts, 1.0);
      QColor fill = kViolationColor;
      fill.setAlpha(45);
      band->setBrush(fill);
      band->setPen(Qt::NoPen);
      band->setSelectable(false);
    }
  }
  xy_->replot();
  rescale_path();
  timeline_->replot();

  // Summary line.
  const core::TrajectorySummary& s = report.summary;
  const QString verdict =
      report.feasible()
          ? QStringLiteral("<b style='color:#1a7f37'>\u2714 within the limits of %1</b>")
                .arg(QString::fromStdString(profile.name).toHtmlEscaped())
          : QStringLiteral("<b style='color:#c62828'>\u2716 %1 violation%2 of %3's limits</b> (red)")
                .arg(report.violations.size())
                .arg(report.violations.size() == 1 ? "" : "s")
                .arg(QString::fromStdString(profile.name).toHtmlEscaped());
  summary_->setText(
      QStringLiteral(
          "%1 &nbsp;&middot;&nbsp; %2 s, %3 m &nbsp;&middot;&nbsp; |v| \u2264 %4 m/s, |\u03c9| \u2264 %5 "
          "rad/s &nbsp;&middot;&nbsp; wheels \u2264 %6 m/s (limit %7), \u2264 %8 m/s\u00b2 (limit %9)")
          .arg(verdict, num(s.duration_s, 4), num(s.path_length_m, 4), num(s.max_abs_v_mps),
               num(s.max_abs_omega_radps), num(s.max_abs_wheel_speed_mps),
               num(profile.limits.max_wheel_speed_mps), num(s.max_abs_wheel_accel_mps2),
               num(profile.limits.max_wheel_accel_mps2)));

  data_ = std::move(plot_data);
  // The list: violations, then the heading jumps (information: the feedback turns the robot there).
  list_->clear();
  for (const core::Violation& v : report.violations) {
    auto* item = new QTreeWidgetItem(list_);
    item->setText(0, describe(v.kind));
    item->setText(1, QString::number(v.t_start_s, 'f', 2));
    item->setText(2, QString::number(v.t_end_s, 'f', 2));
    item->setText(3, QStringLiteral("%1 %2").arg(num(v.peak), unit_of(v.kind)));
    item->setText(4, QStringLiteral("%1 %2").arg(num(v.limit), unit_of(v.kind)));
    item->setText(5, QStringLiteral("+%1 %2").arg(num(v.excess()), unit_of(v.kind)));
    item->setForeground(0, kViolationColor);
    item->setIcon(0, style()->standardIcon(QStyle::SP_MessageBoxWarning));
    item->setData(0, Qt::UserRole, v.t_start_s);
    item->setData(0, Qt::UserRole + 1, v.t_end_s);
    item->setToolTip(0, tr("Show it on the timeline and the path (double-click a plot to see all)"));
  }
  for (const core::HeadingJump& j : report.heading_jumps) {
    auto* item = new QTreeWidgetItem(list_);
    item->setText(0, tr("heading jump of %1\u00b0 (the feedback turns the robot)")
                         .arg(num(core::rad_to_deg(j.delta_rad), 4)));
    item->setText(1, QString::number(j.t_s, 'f', 2));
    item->setText(2, QString::number(j.t_s, 'f', 2));
    item->setForeground(0, QColor(90, 90, 90));
    item->setIcon(0, style()->standardIcon(QStyle::SP_MessageBoxInformation));
    item->setData(0, Qt::UserRole, j.t_s);
    item->setData(0, Qt::UserRole + 1, j.t_s);
  }
  if (list_->topLevelItemCount() == 0) {
    auto* item = new QTreeWidgetItem(list_);
    item->setText(0, tr("no violations"));
    item->setForeground(0, QColor(90, 90, 90));
    item->setFlags(Qt::ItemIsEnabled);
  }
}

}  // namespace ts::ui::designer
