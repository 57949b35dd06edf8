#include "trackstation/ui/live_plots.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QSaveFile>
#include <QSplitter>
#include <QToolButton>
#include <QVBoxLayout>

#include <qcustomplot.h>

#include "live_plots_internal.hpp"
#include "plot_style.hpp"

#include "trackstation/ui/run_plots.hpp"

namespace ts::ui {

using namespace live;  // LivePlots' constants and the kit's names

// ---------------------------------------------------------------------------------------------

LivePlots::LivePlots(QWidget* parent) : QWidget(parent), cursor_t_s_(kNaN) {
  xy_ = new QCustomPlot(this);
  velocity_ = new QCustomPlot(this);
  errors_ = new QCustomPlot(this);
  xy_->setObjectName(QStringLiteral("xy"));
  velocity_->setObjectName(QStringLiteral("velocity"));
  errors_->setObjectName(QStringLiteral("errors"));
  for (QCustomPlot* p : {xy_, velocity_, errors_}) {
    p->setMinimumSize(240, 160);
    p->setFocusPolicy(Qt::StrongFocus);
    p->setContextMenuPolicy(Qt::CustomContextMenu);
    p->setPlottingHint(QCP::phFastPolylines, true);
    p->setNotAntialiasedElements(QCP::aeGrid | QCP::aeAxes);
    p->setAutoAddPlottableToLegend(false);
    p->installEventFilter(this);
    connect(p, &QWidget::customContextMenuRequested, this,
            [this, p](const QPoint& pos) { show_context_menu(p, pos); });
  }

  auto* bar = new QHBoxLayout;
  bar->setContentsMargins(4, 2, 4, 0);
  follow_button_ = new QToolButton(this);
  follow_button_->setText(tr("Follow"));
  follow_button_->setToolTip(tr("Keep the time axes on the newest sample"));
  follow_button_->setCheckable(true);
  follow_button_->setChecked(follow_);
  follow_button_->setObjectName(QStringLiteral("follow"));
  connect(follow_button_, &QToolButton::toggled, this, [this](bool on) { set_follow(on); });
  auto* reset_button = new QToolButton(this);
  reset_button->setText(tr("Reset view"));
  reset_button->setToolTip(tr("Time over all data, value axes on the data, path fitted"));
  reset_button->setObjectName(QStringLiteral("reset_view"));
  connect(reset_button, &QToolButton::clicked, this, [this] { reset_view(); });
  status_ = new QLabel(this);
  status_->setObjectName(QStringLiteral("status"));
  bar->addWidget(follow_button_);
  bar->addWidget(reset_button);
  bar->addSpacing(12);
  bar->addWidget(status_, 1);

  auto* right = new QSplitter(Qt::Vertical, this);
  right->addWidget(velocity_);
  right->addWidget(errors_);
  right->setChildrenCollapsible(false);
  auto* split = new QSplitter(Qt::Horizontal, this);
  split->addWidget(xy_);
  split->addWidget(right);
  split->setStretchFactor(0, 5);
  split->setStretchFactor(1, 6);
  split->setChildrenCollapsible(false);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->setSpacing(2);
  layout->addLayout(bar);
  layout->addWidget(split, 1);

  build_xy();
  build_time_plot(velocity_, tr("Velocities"),
                  {QStringLiteral("v [m/s]"), QString::fromUtf8("\u03c9 [rad/s]")}, {0.1, 0.2});
  build_time_plot(errors_, tr("Tracking error"),
                  {QString::fromUtf8("e\u2081, e\u2082 [m]"), QString::fromUtf8("e\u2083 [rad]")},
                  {0.02, 0.05});
  apply_theme();

  timer_.setInterval(kTimerIntervalMs);
  connect(&timer_, &QTimer::timeout, this, [this] { on_tick(); });
  timer_.start();
  update_time_range();
}

LivePlots::~LivePlots() = default;

void LivePlots::build_xy() {
  QCustomPlot* p = xy_;
  p->plotLayout()->clear();
  xy_legend_ = header_row(p, tr("Path"), 3);
  QCPAxisRect* rect = new_rect(p, QStringLiteral("x [m]"), QStringLiteral("y [m]"));
  p->plotLayout()->addElement(1, 0, rect);
  rect->setRangeDrag(Qt::Horizontal | Qt::Vertical);
  rect->setRangeZoom(Qt::Horizontal | Qt::Vertical);
  p->setInteractions(QCP::iRangeDrag | QCP::iRangeZoom);
  QCPAxis* xa = rect->axis(QCPAxis::atBottom);
  QCPAxis* ya = rect->axis(QCPAxis::atLeft);

  ref_path_ = new QCPCurve(xa, ya);
  ref_path_->setName(tr("reference"));
  robot_path_ = new QCPCurve(xa, ya);
  robot_path_->setName(tr("robot"));
  start_dot_ = p->addGraph(xa, ya);
  start_dot_->setName(tr("start"));
  start_dot_->setLineStyle(QCPGraph::lsNone);
  segment_dots_ = p->addGraph(xa, ya);
  segment_dots_->setName(tr("segment start"));
  segment_dots_->setLineStyle(QCPGraph::lsNone);
  ref_point_ = p->addGraph(xa, ya);
  ref_point_->setName(tr("reference at t"));
  ref_point_->setLineStyle(QCPGraph::lsNone);
  glyph_ = new QCPCurve(xa, ya);
  glyph_->setName(tr("robot at t"));
  // The glyph's legend entry: an empty graph with a triangle marker (a filled curve's own icon is
  // a bar).
  glyph_legend_ = p->addGraph(xa, ya);
  glyph_legend_->setName(tr("robot at t"));
  glyph_legend_->setLineStyle(QCPGraph::lsNone);
  for (QCPAbstractPlottable* plottable : std::initializer_list<QCPAbstractPlottable*>{
           ref_path_, start_dot_, segment_dots_, robot_path_, glyph_legend_, ref_point_})
    plottable->addToLegend(xy_legend_);
  connect(xa, qOverload<const QCPRange&>(&QCPAxis::rangeChanged), this, [this] { on_xy_range_changed(); });
  connect(ya, qOverload<const QCPRange&>(&QCPAxis::rangeChanged), this, [this] { on_xy_range_changed(); });
}

void LivePlots::build_time_plot(QCustomPlot* p, const QString& title_text,
                                const std::vector<QString>& y_labels, const std::vector<double>& min_spans) {
  p->plotLayout()->clear();
  QCPLegend* legend = header_row(p, title_text, 4);
  auto* group = new QCPMarginGroup(p);
  p->setInteractions(QCP::iRangeDrag | QCP::iRangeZoom);

  const bool is_velocity = p == velocity_;
  for (std::size_t i = 0; i < y_labels.size(); ++i) {
    const bool last = i + 1 == y_labels.size();
    QCPAxisRect* rect = new_rect(p, last ? QStringLiteral("t [s]") : QString(), y_labels[i]);
    rect->setMarginGroup(QCP::msLeft | QCP::msRight, group);
    rect->setRangeDrag(Qt::Horizontal);
    rect->setRangeZoom(Qt::Horizontal);
    if (!last) rect->axis(QCPAxis::atBottom)->setTickLabels(false);
    p->plotLayout()->addElement(static_cast<int>(i) + 1, 0, rect);
    // Room for tick labels such as "-0.25": the velocity and error plots' rects line up.
    rect->setMinimumMargins(QMargins(66, 4, 12, 4));
    TimeRect tr_;
    tr_.plot = p;
    tr_.rect = rect;
    tr_.min_span = min_spans[i];
    QCPAxis* xa = rect->axis(QCPAxis::atBottom);
    QCPAxis* ya = rect->axis(QCPAxis::atLeft);
    auto add = [&](Column column, const QString& name, int style, const QString& short_name) {
      QCPGraph* g = p->addGraph(xa, ya);
      g->setName(name);
      tr_.series.push_back({g, column, style, short_name});
      return g;
    };
    if (is_velocity) {
      const Column cmd = i == 0 ? Column::kVCmd : Column::kOmegaCmd;
      const Column meas = i == 0 ? Column::kVMeas : Column::kOmegaMeas;
      // Measured: averaged over the interval before each sample (step to the right); commands are
      // held over the interval after (step to the left).
      QCPGraph* m = add(meas, tr("measured"), QCPGraph::lsStepRight, tr("meas"));
      QCPGraph* c = add(cmd, tr("commanded"), QCPGraph::lsStepLeft, tr("cmd"));
      tr_.reference_row = static_cast<int>(i);
      tr_.reference = p->addGraph(xa, ya);
      tr_.reference->setName(tr("reference"));  // the trajectory's feedforward v_r, omega_r
      tr_.reference->setLineStyle(QCPGraph::lsStepLeft);
      if (i == 0) {
        tr_.reference->addToLegend(legend);
        c->addToLegend(legend);
        m->addToLegend(legend);
      }
    } else if (i == 0) {
      add(Column::kE1, QString::fromUtf8("e\u2081 along"), QCPGraph::lsLine, QString::fromUtf8("e\u2081"))
          ->addToLegend(legend);
      add(Column::kE2, QString::fromUtf8("e\u2082 lateral"), QCPGraph::lsLine, QString::fromUtf8("e\u2082"))
          ->addToLegend(legend);
    } else {
      add(Column::kE3, QString::fromUtf8("e\u2083 heading"), QCPGraph::lsLine, QString::fromUtf8("e\u2083"))
          ->addToLegend(legend);
    }
    tr_.cursor = vertical_line(p, rect, 0.0);
    tr_.cursor->setVisible(false);
    tr_.cursor_label = top_label(p, rect, 0.0, QString(), QColor());
    tr_.cursor_label->setVisible(false);
    connect(xa, qOverload<const QCPRange&>(&QCPAxis::rangeChanged), this,
            [this, p](const QCPRange& r) { on_time_range_changed(p, r.lower, r.upper); });
    connect(ya, qOverload<const QCPRange&>(&QCPAxis::rangeChanged), this, [this] {
      if (!updating_) time_dirty_ = true;
    });
    time_rects_.push_back(tr_);
  }
  p->plotLayout()->setRowSpacing(4);
  connect(p, &QCustomPlot::mousePress, this, [this, p](QMouseEvent* e) { time_mouse_press(p, e); });
  connect(p, &QCustomPlot::mouseMove, this, [this, p](QMouseEvent* e) { time_mouse_move(p, e); });
  connect(p, &QCustomPlot::mouseRelease, this, [this, p](QMouseEvent* e) { time_mouse_release(p, e); });
  connect(p, &QCustomPlot::mouseWheel, this, [this, p](QWheelEvent* e) { time_wheel(p, e); });
}

void LivePlots::apply_theme() {
  const Theme t = theme_for(palette());
  for (QCustomPlot* p : {xy_, velocity_, errors_}) {
    p->setBackground(t.bg);
    for (QCPAxisRect* rect : p->axisRects()) {
      rect->setBackground(t.bg);
      for (QCPAxis* axis : rect->axes()) style_axis(axis, t);
    }
    for (QCPLayoutElement* element : p->plotLayout()->elements(true)) {
      if (auto* title = qobject_cast<QCPTextElement*>(element)) title->setTextColor(t.fg);
      if (auto* legend = qobject_cast<QCPLegend*>(element)) legend->setTextColor(t.fg);
    }
  }
  ref_path_->setPen(pen(t.reference, 1.5, Qt::DashLine));
  robot_path_->setPen(pen(t.robot, 2.0));
  start_dot_->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssSquare, t.reference, t.bg, 9));
  segment_dots_->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssDisc, t.reference, t.reference, 6));
  ref_point_->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssCircle, pen(t.reference, 2.0), t.bg, 11));
  glyph_->setPen(pen(t.fg, 1.2));
  glyph_->setBrush(QBrush(t.robot));
  glyph_legend_->setScatterStyle(
      QCPScatterStyle(QCPScatterStyle::ssTriangle, pen(t.fg, 1.2), QBrush(t.robot), 10));
  for (TimeRect& r : time_rects_) {
    for (TimeSeries& s : r.series) {
      QColor c;
      double width = 1.6;
      switch (s.column) {
        case Column::kVCmd:
        case Column::kOmegaCmd:
          c = t.command;
          width = 1.4;
          break;
        case Column::kVMeas:
        case Column::kOmegaMeas:
          c = t.measured;
          width = 2.6;
          break;
        case Column::kE1:
          c = t.e1;
          break;
        case Column::kE2:
          c = t.e2;
          break;
        default:
          c = t.e3;
          break;
      }
      s.graph->setPen(pen(c, width));
    }
    if (r.reference != nullptr) r.reference->setPen(pen(t.reference, 1.5, Qt::DashLine));
    r.cursor->setPen(pen(t.cursor, 1.2));
    if (r.cursor_label != nullptr) {
      r.cursor_label->setColor(t.fg);
      QColor fill = t.bg;
      fill.setAlpha(220);
      r.cursor_label->setBrush(QBrush(fill));
      r.cursor_label->setPen(pen(t.cursor, 1));
    }
  }
  follow_button_->setChecked(follow_);
  marks_dirty_ = true;
  mark_all_dirty();
}

void LivePlots::changeEvent(QEvent* event) {
  QWidget::changeEvent(event);
  if (event->type() == QEvent::PaletteChange) apply_theme();
}

// ---------------------------------------------------------------------------------------------
// Data in.

void LivePlots::set_robot_profile(const core::RobotProfile& profile) {
  buffer_.set_wheel_base_m(profile.geometry.wheel_base_m);
  mark_all_dirty();
}

void LivePlots::set_reference(const core::Trajectory& trajectory) {
  has_reference_ = !trajectory.samples.empty();
  ref_t_s_.clear();
  ref_x_m_.clear();
  ref_y_m_.clear();
  ref_v_mps_.clear();
  ref_w_radps_.clear();
  QVector<double> t, v, w;
  for (const core::ReferenceSample& s : trajectory.samples) {
    ref_t_s_.push_back(s.t_s);
    ref_x_m_.push_back(s.x_m);
    ref_y_m_.push_back(s.y_m);
    ref_v_mps_.push_back(s.v_mps);
    ref_w_radps_.push_back(s.omega_radps);
    t.push_back(s.t_s);
    v.push_back(s.v_mps);
    w.push_back(s.omega_radps);
  }
  segments_ = trajectory.segments;
  time_rects_[0].reference->setData(t, v, true);
  time_rects_[1].reference->setData(t, w, true);
  ref_x_lo_ = ref_y_lo_ = std::numeric_limits<double>::infinity();
  ref_x_hi_ = ref_y_hi_ = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < ref_x_m_.size(); ++i) {
    ref_x_lo_ = std::min(ref_x_lo_, ref_x_m_[i]);
    ref_x_hi_ = std::max(ref_x_hi_, ref_x_m_[i]);
    ref_y_lo_ = std::min(ref_y_lo_, ref_y_m_[i]);
    ref_y_hi_ = std::max(ref_y_hi_, ref_y_m_[i]);
  }
  // The path, reduced to a ten-thousandth of its size (a long sampled reference stays cheap).
  QVector<QCPCurveData> path;
  const double tol = has_reference_ ? 1e-4 * std::hypot(ref_x_hi_ - ref_x_lo_, ref_y_hi_ - ref_y_lo_) : 0.0;
  for (std::size_t i = 0; i < ref_x_m_.size(); ++i) {
    const bool end = i + 1 == ref_x_m_.size();
    if (!path.isEmpty() && !end &&
        std::hypot(ref_x_m_[i] - path.back().key, ref_y_m_[i] - path.back().value) < tol)
      continue;
    path.push_back(QCPCurveData(static_cast<double>(path.size()), ref_x_m_[i], ref_y_m_[i]));
  }
  ref_path_->data()->set(path, true);
  ref_reducer_ = PathReducer{};
  QVector<double> sx, sy;
  for (const core::SegmentSpan& seg : segments_) {
    auto it = std::lower_bound(ref_t_s_.begin(), ref_t_s_.end(), seg.t_start_s - 1e-9);
    if (it == ref_t_s_.end() || it == ref_t_s_.begin()) continue;
    const auto i = static_cast<std::size_t>(it - ref_t_s_.begin());
    sx.push_back(ref_x_m_[i]);
    sy.push_back(ref_y_m_[i]);
  }
  segment_dots_->setData(sx, sy);
  if (has_reference_) {
    start_dot_->setData({ref_x_m_.front()}, {ref_y_m_.front()});
  } else {
    start_dot_->data()->clear();
  }
  marks_dirty_ = true;
  mark_all_dirty();
}

void LivePlots::clear_reference() {
  set_reference(core::Trajectory{});
}

void LivePlots::append(const link::TelemetrySample& sample) {
  buffer_.append(sample);
}

void LivePlots::append_many(const std::vector<link::TelemetrySample>& samples) {
  for (const auto& s : samples) buffer_.append(s);
}

void LivePlots::clear() {
  buffer_.clear();
  cursor_t_s_ = kNaN;
  robot_path_->data()->clear();
  if (!has_reference_) ref_path_->data()->clear();
  robot_reducer_ = PathReducer{};
  ref_reducer_ = PathReducer{};
  marks_dirty_ = true;
  mark_all_dirty();
}

void LivePlots::set_events(std::vector<std::pair<double, QString>> events_s) {
  events_ = std::move(events_s);
  std::sort(events_.begin(), events_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  marks_dirty_ = true;
  time_dirty_ = true;
}

// ---------------------------------------------------------------------------------------------

QCustomPlot* LivePlots::plot(const QString& which) {
  if (which == QLatin1String("xy")) return xy_;
  if (which == QLatin1String("velocity")) return velocity_;
  if (which == QLatin1String("errors")) return errors_;
  return nullptr;
}

bool LivePlots::export_plot(const QString& which, const QString& path, QString* error) {
  auto fail = [&](const QString& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  QCustomPlot* p = plot(which);
  if (p == nullptr) return fail(tr("unknown plot \"%1\" (expected xy, velocity or errors)").arg(which));
  const QString suffix = QFileInfo(path).suffix().toLower();
  if (suffix != QLatin1String("png") && suffix != QLatin1String("svg"))
    return fail(tr("%1: unsupported file type \"%2\" (use .png or .svg)").arg(path, suffix));
  replot_now();
  const int w = std::max(400, p->width()), h = std::max(300, p->height());
  const QByteArray bytes = render_bytes(p, suffix == QLatin1String("svg"), w, h, which);
  if (bytes.isEmpty()) return fail(tr("%1: cannot render the %2 plot").arg(path, which));
  QSaveFile file(path);
  if (!file.open(QIODevice::WriteOnly) || file.write(bytes) != bytes.size() || !file.commit())
    return fail(tr("%1: cannot write: %2").arg(path, file.errorString()));
  // Rendering at another size relaid the plot out: back to the widget's own layout.
  mark_all_dirty();
  replot_now();
  return true;
}

}  // namespace ts::ui
