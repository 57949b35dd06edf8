#include "trackstation/ui/live_plots.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <QBuffer>
#include <QFileDialog>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QKeyEvent>
#include <QLabel>
#include <QMenu>
#include <QMessageBox>
#include <QSaveFile>
#include <QSplitter>
#include <QSvgGenerator>
#include <QToolButton>
#include <QVBoxLayout>

#include <qcustomplot.h>

#include "plot_helpers.hpp"

#include "trackstation/ui/run_plots.hpp"

namespace ts::ui {
namespace {

using Column = TelemetryBuffer::Column;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kTimerIntervalMs = 33;   // ~30 Hz
constexpr double kGlyphSizePx = 11.0;  // robot glyph: half its length in pixels
constexpr double kCursorGrabPx = 5.0;  // a press this close to the cursor line drags it
constexpr double kClickSlopPx = 4.0;   // a press and release closer than this is a click
const char* const kFontFamily = "DejaVu Sans";

/// Colours for the current palette: Okabe-Ito hues (distinct for colour-blind readers), lighter
/// variants on a dark background; neutral elements are mixed from the palette's text and base.
struct Theme {
  QColor bg, fg, grid, subtle, reference, robot, command, measured, e1, e2, e3, event, segment, cursor;
};

QColor mix(const QColor& a, const QColor& b, double t) {
  return QColor::fromRgbF(static_cast<float>(a.redF() + (b.redF() - a.redF()) * t),
                          static_cast<float>(a.greenF() + (b.greenF() - a.greenF()) * t),
                          static_cast<float>(a.blueF() + (b.blueF() - a.blueF()) * t));
}

Theme theme_for(const QPalette& palette) {
  Theme t;
  t.bg = palette.color(QPalette::Base);
  t.fg = palette.color(QPalette::Text);
  const bool dark = t.bg.lightnessF() < 0.5;
  t.grid = mix(t.bg, t.fg, 0.12);
  t.subtle = mix(t.bg, t.fg, 0.6);
  t.reference = mix(t.bg, t.fg, 0.8);
  t.segment = mix(t.bg, t.fg, 0.35);
  t.cursor = mix(t.bg, t.fg, 0.9);
  t.robot = dark ? QColor(86, 180, 233) : QColor(0, 114, 178);
  t.command = dark ? QColor(240, 170, 50) : QColor(230, 120, 0);
  t.measured = dark ? QColor(40, 190, 140) : QColor(0, 158, 115);
  t.e1 = t.robot;
  t.e2 = dark ? QColor(240, 120, 70) : QColor(213, 94, 0);
  t.e3 = t.measured;
  t.event = dark ? QColor(230, 150, 200) : QColor(190, 70, 150);
  return t;
}

using plot::pen;

void style_axis(QCPAxis* axis, const Theme& t) {
  axis->setBasePen(pen(t.subtle, 1));
  axis->setTickPen(pen(t.subtle, 1));
  axis->setSubTickPen(pen(t.subtle, 1));
  axis->setTickLabelColor(t.fg);
  axis->setLabelColor(t.fg);
  axis->grid()->setPen(pen(t.grid, 1));
  axis->grid()->setZeroLinePen(pen(mix(t.bg, t.fg, 0.3), 1));
  axis->grid()->setSubGridVisible(false);
}

QCPAxisRect* new_rect(QCustomPlot* plot, const QString& x_label, const QString& y_label) {
  auto* rect = new QCPAxisRect(plot, true);
  for (QCPAxis* axis : {rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft)}) {
    axis->setLabelFont(QFont(kFontFamily, 9));
    axis->setTickLabelFont(QFont(kFontFamily, 8));
    axis->setPadding(2);
    axis->setLabelPadding(2);
  }
  rect->axis(QCPAxis::atBottom)->setLabel(x_label);
  rect->axis(QCPAxis::atLeft)->setLabel(y_label);
  rect->axis(QCPAxis::atTop)->setVisible(false);
  rect->axis(QCPAxis::atRight)->setVisible(false);
  rect->setMinimumMargins(QMargins(4, 4, 12, 4));
  return rect;
}

QCPLegend* new_legend(QCustomPlot* plot, int wrap) {
  auto* legend = new QCPLegend;
  legend->setVisible(true);
  legend->setFont(QFont(kFontFamily, 8));
  legend->setBrush(Qt::NoBrush);
  legend->setBorderPen(Qt::NoPen);
  legend->setIconSize(22, 12);
  legend->setFillOrder(QCPLayoutGrid::foColumnsFirst);
  legend->setWrap(wrap);
  legend->setColumnSpacing(14);
  legend->setRowSpacing(0);
  legend->setMargins(QMargins(4, 0, 4, 0));
  (void)plot;
  return legend;
}

/// Places a plot's header legend so that every item shows in full at the plot's current width:
/// beside the title in as few rows as fit (at most two), else in its own rows under the title.
/// Called before every replot (the plot may have been resized); GUI thread.
void fit_header_legend(QCustomPlot* plot, QCPLegend* legend) {
  auto* row = qobject_cast<QCPLayoutGrid*>(legend->layout());
  if (row == nullptr || row->element(0, 0) == nullptr) return;
  const int title_px = row->element(0, 0)->minimumOuterSizeHint().width();
  const int available_px = plot->viewport().width();
  const int count = legend->itemCount();
  if (count == 0 || available_px <= 0) return;
  auto width_with = [&](int wrap) {
    legend->setWrap(wrap);
    legend->setFillOrder(QCPLayoutGrid::foColumnsFirst, true);
    return legend->minimumOuterSizeHint().width();
  };
  auto rows_of = [&](int wrap) { return (count + wrap - 1) / wrap; };
  int wrap = count;
  bool beside = false;
  for (; wrap >= 1; --wrap) {
    if (rows_of(wrap) > 2) break;
    if (title_px + width_with(wrap) <= available_px) {
      beside = true;
      break;
    }
  }
  if (!beside)
    for (wrap = count; wrap > 1; --wrap)
      if (width_with(wrap) <= available_px) break;
  width_with(std::max(wrap, 1));
  const bool is_beside =
      row->hasElement(0, 1) && row->element(0, 1) == legend;  // element() warns on an empty cell
  if (beside != is_beside) {
    row->take(legend);
    row->addElement(beside ? 0 : 1, beside ? 1 : 0, legend);
  }
}

/// Row 0 of a plot: the title, then the legend beside it, left-aligned (a spacer takes the rest);
/// fit_header_legend() moves the legend under the title when the plot is too narrow for both.
QCPLegend* header_row(QCustomPlot* plot, const QString& title_text, int wrap) {
  auto* row = new QCPLayoutGrid;
  plot->plotLayout()->addElement(0, 0, row);
  auto* title = new QCPTextElement(plot, title_text, QFont(kFontFamily, 10, QFont::Bold));
  title->setMargins(QMargins(8, 4, 10, 2));
  title->setObjectName(QStringLiteral("title"));
  row->addElement(0, 0, title);
  QCPLegend* legend = new_legend(plot, wrap);
  row->addElement(0, 1, legend);
  legend->setLayer(QStringLiteral("legend"));
  legend->setMargins(QMargins(4, 4, 4, 2));
  row->addElement(0, 2, new QCPLayoutElement(plot));
  row->addElement(1, 2, new QCPLayoutElement(plot));
  row->setColumnStretchFactor(0, 0.001);
  row->setColumnStretchFactor(1, 0.001);
  row->setColumnStretchFactor(2, 1.0);
  row->setColumnSpacing(0);
  row->setRowSpacing(0);
  plot->plotLayout()->setRowStretchFactor(0, 0.001);
  plot->plotLayout()->setRowSpacing(0);
  QObject::connect(plot, &QCustomPlot::beforeReplot, legend,
                   [plot, legend] { fit_header_legend(plot, legend); });
  return legend;
}

/// Lays the header out for the plot's current width so no legend entry is clipped in a narrow
/// dock: the legend beside the title in as many columns as fit, or, when that would take more rows,
/// the legend on its own row under the title.
void fit_header(QCustomPlot* plot) {
  auto* row = qobject_cast<QCPLayoutGrid*>(plot->plotLayout()->element(0, 0));
  if (row == nullptr) return;
  auto* title = qobject_cast<QCPTextElement*>(row->element(0, 0));
  const bool below =
      row->rowCount() > 1 && row->hasElement(1, 0) && qobject_cast<QCPLegend*>(row->element(1, 0));
  auto* legend = qobject_cast<QCPLegend*>(below ? row->element(1, 0) : row->element(0, 1));
  if (title == nullptr || legend == nullptr) return;
  // elementCount() counts empty cells of the grid too: count the entries.
  int entries = 0, item_w = 0;
  for (int i = 0; i < legend->elementCount(); ++i) {
    if (QCPLayoutElement* item = legend->elementAt(i)) {
      ++entries;
      item_w = std::max(item_w, item->minimumOuterSizeHint().width());
    }
  }
  if (entries == 0) return;
  const int spacing = legend->columnSpacing();
  const int margins = legend->margins().left() + legend->margins().right() + 8;
  const int title_w = static_cast<QCPLayoutElement*>(title)->minimumOuterSizeHint().width();
  auto columns_in = [&](int avail) {
    return std::clamp((avail + spacing) / std::max(1, item_w + spacing), 1, entries);
  };
  auto rows_of = [&](int columns) { return (entries + columns - 1) / columns; };
  const int beside = columns_in(plot->width() - title_w - margins);
  const int under = columns_in(plot->width() - margins);
  const bool want_below = rows_of(under) + 1 < rows_of(beside);
  if (want_below != below) {
    row->take(legend);
    if (want_below) {
      row->addElement(1, 0, legend);
    } else {
      row->addElement(0, 1, legend);
    }
  }
  // Balanced rows: 5 entries in 3 columns rather than 4 + 1.
  const int fit = want_below ? under : beside;
  const int columns = (entries + rows_of(fit) - 1) / rows_of(fit);
  if (legend->wrap() != columns || legend->columnCount() != columns) {
    legend->setWrap(columns);
    legend->setFillOrder(QCPLayoutGrid::foColumnsFirst, true);
    legend->simplify();  // no empty rows or columns left from the previous arrangement
  }
}

/// A vertical line at x = t_s across `rect` (y in axis-rect ratio, 0 top, 1 bottom).
QCPItemStraightLine* vertical_line(QCustomPlot* plot, QCPAxisRect* rect, double t_s) {
  auto* line = new QCPItemStraightLine(plot);
  line->setClipAxisRect(rect);
  for (QCPItemPosition* p : {line->point1, line->point2}) {
    p->setAxes(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
    p->setAxisRect(rect);
    p->setTypeX(QCPItemPosition::ptPlotCoords);
    p->setTypeY(QCPItemPosition::ptAxisRectRatio);
  }
  line->point1->setCoords(t_s, 0.0);
  line->point2->setCoords(t_s, 1.0);
  line->setSelectable(false);
  return line;
}

QCPItemText* top_label(QCustomPlot* plot, QCPAxisRect* rect, double t_s, const QString& text,
                       const QColor& color) {
  auto* label = new QCPItemText(plot);
  label->setClipAxisRect(rect);
  label->position->setAxes(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
  label->position->setAxisRect(rect);
  label->position->setTypeX(QCPItemPosition::ptPlotCoords);
  label->position->setTypeY(QCPItemPosition::ptAxisRectRatio);
  label->position->setCoords(t_s, 0.0);
  label->setPositionAlignment(Qt::AlignLeft | Qt::AlignTop);
  label->setPadding(QMargins(3, 1, 3, 1));
  label->setFont(QFont(kFontFamily, 8));
  label->setColor(color);
  label->setText(text);
  label->setSelectable(false);
  return label;
}

QCPRange padded(double lo, double hi, double min_span) {
  if (!(lo <= hi)) {
    lo = -0.5 * min_span;
    hi = 0.5 * min_span;
  }
  double span = hi - lo;
  if (span < min_span) {
    const double mid = 0.5 * (lo + hi);
    lo = mid - 0.5 * min_span;
    hi = mid + 0.5 * min_span;
    span = min_span;
  }
  return QCPRange(lo - 0.08 * span, hi + 0.08 * span);
}

/// The layout passes of QCustomPlot::replot without drawing, so axis rects have their final size.
void layout_only(QCustomPlot* plot) {
  plot->setViewport(plot->rect());
  for (auto phase :
       {QCPLayoutElement::upPreparation, QCPLayoutElement::upMargins, QCPLayoutElement::upLayout})
    plot->plotLayout()->update(phase);
}

/// Renders `plot` at w x h to PNG or SVG bytes; empty on failure.
QByteArray render_bytes(QCustomPlot* plot, bool svg, int w, int h, const QString& title) {
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  if (!svg) {
    const QPixmap pixmap = plot->toPixmap(w, h, 1.0);
    if (pixmap.isNull() || !pixmap.save(&buffer, "PNG")) return {};
    return bytes;
  }
  QSvgGenerator generator;
  generator.setOutputDevice(&buffer);
  generator.setSize(QSize(w, h));
  generator.setViewBox(QRect(0, 0, w, h));
  generator.setResolution(96);
  generator.setTitle(title);
  generator.setDescription(QStringLiteral("TrackStation live plot"));
  QCPPainter painter;
  if (!painter.begin(&generator)) return {};
  painter.setMode(QCPPainter::pmVectorized);
  painter.setMode(QCPPainter::pmNoCaching);
  plot->toPainter(&painter, w, h);
  painter.end();
  return bytes;
}

}  // namespace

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
// View state.

void LivePlots::set_cursor_time(double t_s) {
  if (std::isnan(t_s) && std::isnan(cursor_t_s_)) return;
  if (t_s == cursor_t_s_) return;
  cursor_t_s_ = t_s;
  time_dirty_ = true;
  xy_dirty_ = true;
}

void LivePlots::user_set_cursor(double t_s) {
  if (!buffer_.empty()) {
    // Snap to the nearest sample inside the data, so the glyph and the line agree.
    const double lo = buffer_.t_s(0), hi = buffer_.t_s(buffer_.size() - 1);
    t_s = buffer_.t_s(buffer_.nearest_index(std::clamp(t_s, lo, hi)));
  }
  set_cursor_time(t_s);
  replot_now();
  emit cursor_time_changed(t_s);
}

void LivePlots::set_follow(bool on) {
  if (on == follow_) return;
  follow_ = on;
  if (on) time_manual_ = false;
  {
    const QSignalBlocker block(follow_button_);
    follow_button_->setChecked(on);
  }
  time_dirty_ = true;
  xy_dirty_ = true;
  emit follow_changed(on);
}

void LivePlots::set_follow_window_s(double window_s) {
  if (!(window_s > 0) || !std::isfinite(window_s)) return;
  follow_window_s_ = window_s;
  time_dirty_ = true;
}

void LivePlots::reset_view() {
  time_manual_ = false;
  xy_manual_ = false;
  for (TimeRect& r : time_rects_) {
    r.auto_value = true;
    r.rect->setRangeZoom(Qt::Horizontal);
    r.rect->setRangeDrag(Qt::Horizontal);
  }
  if (follow_) follow_window_s_ = 30.0;
  mark_all_dirty();
  replot_now();
}

void LivePlots::mark_all_dirty() {
  time_dirty_ = true;
  xy_dirty_ = true;
}

std::pair<double, double> LivePlots::data_time_range() const {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  if (!buffer_.empty()) {
    lo = buffer_.t_s(0);
    hi = buffer_.t_s(buffer_.size() - 1);
  }
  if (has_reference_) {
    lo = std::min(lo, ref_t_s_.front());
    hi = std::max(hi, ref_t_s_.back());
  }
  if (!(lo <= hi)) return {0.0, 10.0};
  if (!(hi > lo)) hi = lo + 1.0;
  return {lo, hi};
}

void LivePlots::update_time_range() {
  const auto [lo, hi] = data_time_range();
  if (follow_) {
    const double newest = buffer_.empty() ? lo : buffer_.t_s(buffer_.size() - 1);
    const double w = follow_window_s_;
    // Until the window is full the run grows from the left edge.
    const double lower = std::max(newest - w, lo);
    set_time_range(lower, lower + w * 1.02);
  } else if (!time_manual_) {
    set_time_range(lo, hi);
  }
}

void LivePlots::set_time_range(double lower, double upper) {
  const bool was = updating_;
  updating_ = true;
  for (TimeRect& r : time_rects_) r.rect->axis(QCPAxis::atBottom)->setRange(lower, upper);
  updating_ = was;
  time_lower_s_ = lower;
  time_upper_s_ = upper;
}

void LivePlots::on_time_range_changed(QCustomPlot* source, double lower, double upper) {
  (void)source;
  if (updating_) return;
  // The user zoomed (wheel) or panned (drag) one time axis: all follow.
  set_time_range(lower, upper);
  if (follow_ && !press_plot_) {
    // A wheel zoom while following sets the window and keeps following.
    follow_window_s_ = std::max(1e-3, (upper - lower) / 1.02);
    update_time_range();
  } else {
    if (follow_) {
      set_follow(false);  // a drag (pan) leaves follow mode
      drag_turned_follow_off_ = true;
    }
    time_manual_ = true;
  }
  time_dirty_ = true;
  refresh_time_data();  // before QCustomPlot's own queued replot draws the new range
  refresh_value_ranges();
  stack_event_labels();
}

void LivePlots::on_xy_range_changed() {
  if (updating_) return;
  QCPAxisRect* rect = xy_->axisRect(0);
  const QCPRange xr = rect->axis(QCPAxis::atBottom)->range();
  const QCPRange yr = rect->axis(QCPAxis::atLeft)->range();
  xy_manual_ = true;
  xy_cx_m_ = xr.center();
  xy_cy_m_ = yr.center();
  xy_m_per_px_ = xr.size() / std::max(1, rect->width());
  xy_dirty_ = true;
}

// ---------------------------------------------------------------------------------------------
// Mouse and keyboard.

QCPAxisRect* LivePlots::time_rect_at(QCustomPlot* p, const QPointF& pos) const {
  for (const TimeRect& r : time_rects_) {
    if (r.plot == p && r.rect->rect().contains(pos.toPoint())) return r.rect;
  }
  return nullptr;
}

void LivePlots::time_mouse_press(QCustomPlot* p, QMouseEvent* e) {
  press_plot_ = p;
  press_pos_ = e->position();
  dragging_cursor_ = false;
  drag_turned_follow_off_ = false;
  QCPAxisRect* rect = time_rect_at(p, e->position());
  if (rect == nullptr || e->button() != Qt::LeftButton) return;
  const bool ctrl = (e->modifiers() & Qt::ControlModifier) != 0;
  rect->setRangeDrag(ctrl ? Qt::Vertical : Qt::Horizontal);
  if (ctrl) {
    for (TimeRect& r : time_rects_) {
      if (r.rect == rect) r.auto_value = false;
    }
  }
  if (std::isfinite(cursor_t_s_)) {
    const double px = rect->axis(QCPAxis::atBottom)->coordToPixel(cursor_t_s_);
    if (std::abs(px - e->position().x()) <= kCursorGrabPx) {
      dragging_cursor_ = true;
      p->setInteraction(QCP::iRangeDrag, false);  // the axis rect sees this before it handles the press
    }
  }
}

void LivePlots::time_mouse_move(QCustomPlot* p, QMouseEvent* e) {
  if (!dragging_cursor_ || press_plot_ != p) return;
  QCPAxisRect* rect = p->axisRect(0);
  user_set_cursor(rect->axis(QCPAxis::atBottom)->pixelToCoord(e->position().x()));
}

void LivePlots::time_mouse_release(QCustomPlot* p, QMouseEvent* e) {
  const bool was_dragging_cursor = dragging_cursor_;
  dragging_cursor_ = false;
  p->setInteraction(QCP::iRangeDrag, true);
  const QPointF delta = e->position() - press_pos_;
  const bool click = press_plot_ == p && std::abs(delta.x()) + std::abs(delta.y()) < kClickSlopPx;
  press_plot_ = nullptr;
  if (e->button() != Qt::LeftButton || was_dragging_cursor || !click) return;
  if (QCPAxisRect* rect = time_rect_at(p, e->position()))
    user_set_cursor(rect->axis(QCPAxis::atBottom)->pixelToCoord(e->position().x()));
}

void LivePlots::time_wheel(QCustomPlot* p, QWheelEvent* e) {
  press_plot_ = nullptr;
  QCPAxisRect* rect = time_rect_at(p, e->position());
  if (rect == nullptr) return;
  const bool ctrl = (e->modifiers() & Qt::ControlModifier) != 0;
  rect->setRangeZoom(ctrl ? Qt::Vertical : Qt::Horizontal);
  if (ctrl) {
    for (TimeRect& r : time_rects_) {
      if (r.rect == rect) r.auto_value = false;
    }
  }
}

bool LivePlots::eventFilter(QObject* watched, QEvent* event) {
  if (watched == xy_ && event->type() == QEvent::Resize) {
    xy_dirty_ = true;
    QTimer::singleShot(0, this, [this] { refresh_xy(); });
  }
  if ((watched == velocity_ || watched == errors_) && event->type() == QEvent::Resize) time_dirty_ = true;
  if ((watched == xy_ || watched == velocity_ || watched == errors_) && event->type() == QEvent::Resize)
    fit_header(static_cast<QCustomPlot*>(watched));
  if ((watched == velocity_ || watched == errors_) && event->type() == QEvent::KeyPress && !buffer_.empty()) {
    const auto* key = static_cast<QKeyEvent*>(event);
    const std::size_t n = buffer_.size();
    std::size_t i = std::isfinite(cursor_t_s_) ? buffer_.nearest_index(cursor_t_s_) : n - 1;
    switch (key->key()) {
      case Qt::Key_Left:
        i = i > 0 ? i - 1 : 0;
        break;
      case Qt::Key_Right:
        i = std::min(i + 1, n - 1);
        break;
      case Qt::Key_Home:
        i = 0;
        break;
      case Qt::Key_End:
        i = n - 1;
        break;
      default:
        return QWidget::eventFilter(watched, event);
    }
    user_set_cursor(buffer_.t_s(i));
    return true;
  }
  return QWidget::eventFilter(watched, event);
}

void LivePlots::show_context_menu(QCustomPlot* p, const QPoint& pos) {
  QMenu menu(this);
  QAction* follow = menu.addAction(tr("Follow newest"));
  follow->setCheckable(true);
  follow->setChecked(follow_);
  QAction* reset = menu.addAction(tr("Reset view"));
  menu.addSeparator();
  QAction* exp = menu.addAction(tr("Export..."));
  QAction* chosen = menu.exec(p->mapToGlobal(pos));
  if (chosen == follow) {
    set_follow(!follow_);
    replot_now();
  } else if (chosen == reset) {
    reset_view();
  } else if (chosen == exp) {
    const QString which = p->objectName();
    const QString path = QFileDialog::getSaveFileName(this, tr("Export plot"), which + QStringLiteral(".png"),
                                                      tr("PNG image (*.png);;SVG image (*.svg)"));
    if (path.isEmpty()) return;
    QString error;
    if (!export_plot(which, path, &error)) QMessageBox::warning(this, tr("Export failed"), error);
  }
}

// ---------------------------------------------------------------------------------------------
// Drawing.

void LivePlots::on_tick() {
  if (!isVisible()) return;  // stays dirty; drawn when shown
  replot_now();
}

void LivePlots::replot_now() {
  if (buffer_.revision() != drawn_revision_) mark_all_dirty();
  if (marks_dirty_) {
    rebuild_marks();
    time_dirty_ = true;
  }
  if (time_dirty_) {
    update_time_range();
    refresh_time_data();
    refresh_value_ranges();
    stack_event_labels();
    update_cursor_items();
    velocity_->replot();
    errors_->replot();
    time_dirty_ = false;
  }
  if (xy_dirty_) refresh_xy();
  if (drawn_revision_ != buffer_.revision()) {
    drawn_revision_ = buffer_.revision();
    QString text;
    if (!buffer_.empty()) {
      text = tr("%1 samples, t = %2 s").arg(buffer_.size()).arg(buffer_.t_s(buffer_.size() - 1), 0, 'f', 2);
      if (buffer_.dropped_count() > 0)
        text += tr(", oldest %1 dropped (memory bound)").arg(buffer_.dropped_count());
      if (buffer_.rejected_count() > 0) text += tr(", %1 out of order ignored").arg(buffer_.rejected_count());
    }
    status_->setText(text);
  }
}

void LivePlots::replot_all() {
  mark_all_dirty();
  replot_now();
}

void LivePlots::refresh_time_data() {
  for (TimeRect& r : time_rects_) {
    const QCPRange range = r.rect->axis(QCPAxis::atBottom)->range();
    const int columns = std::max(16, r.rect->width() > 0 ? r.rect->width() : r.plot->width());
    for (TimeSeries& s : r.series) {
      const bool decimated = buffer_.envelope(s.column, range.lower, range.upper, columns, keys_, values_);
      QVector<QCPGraphData> points(static_cast<qsizetype>(keys_.size()));
      for (std::size_t i = 0; i < keys_.size(); ++i)
        points[static_cast<qsizetype>(i)] = QCPGraphData(keys_[i], values_[i]);
      s.graph->data()->set(points, true);
      // Decimated: a line through the envelope (steps would widen it); no antialiasing at several
      // points per pixel column (only costs time).
      s.graph->setLineStyle(decimated ? QCPGraph::lsLine : static_cast<QCPGraph::LineStyle>(s.line_style));
      s.graph->setAntialiased(!decimated);
    }
  }
}

void LivePlots::refresh_value_ranges() {
  const bool was = updating_;
  updating_ = true;
  for (TimeRect& r : time_rects_) {
    if (!r.auto_value) continue;
    const QCPRange range = r.rect->axis(QCPAxis::atBottom)->range();
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    const std::size_t i0 = buffer_.lower_index(range.lower);
    const std::size_t i1 =
        buffer_.lower_index(std::nextafter(range.upper, std::numeric_limits<double>::infinity()));
    for (const TimeSeries& s : r.series) {
      const auto [a, b] = buffer_.min_max(s.column, i0, i1);
      lo = std::min(lo, a);
      hi = std::max(hi, b);
    }
    if (r.reference != nullptr && has_reference_) {
      bool found = false;
      const QCPRange v = r.reference->getValueRange(found, QCP::sdBoth, range);
      if (found) {
        lo = std::min(lo, v.lower);
        hi = std::max(hi, v.upper);
      }
    }
    r.rect->axis(QCPAxis::atLeft)->setRange(padded(lo, hi, r.min_span));
  }
  updating_ = was;
}

void LivePlots::rebuild_marks() {
  marks_dirty_ = false;
  const Theme t = theme_for(palette());
  for (TimeRect& r : time_rects_) {
    for (QCPAbstractItem* item : r.marks) r.plot->removeItem(item);
    r.marks.clear();
    r.event_labels.clear();
    const bool top = r.rect == r.plot->axisRect(0);
    for (const core::SegmentSpan& seg : segments_) {
      if (has_reference_ && seg.t_start_s <= ref_t_s_.front() + 1e-9) continue;
      auto* line = vertical_line(r.plot, r.rect, seg.t_start_s);
      line->setPen(pen(t.segment, 1, Qt::DashLine));
      line->setLayer(QStringLiteral("grid"));
      r.marks.push_back(line);
    }
    for (const auto& [t_s, label] : events_) {
      auto* line = vertical_line(r.plot, r.rect, t_s);
      line->setPen(pen(t.event, 1.4));
      r.marks.push_back(line);
      if (top && !label.isEmpty()) {
        r.event_labels.push_back(top_label(r.plot, r.rect, t_s, label, t.event));
        r.marks.push_back(r.event_labels.back());
      }
    }
  }
}

void LivePlots::stack_event_labels() {
  if (events_.empty()) return;
  for (QCustomPlot* p : {velocity_, errors_}) layout_only(p);  // the rects' sizes as they are drawn
  for (TimeRect& r : time_rects_) {
    if (r.event_labels.empty()) continue;
    const QCPAxis* time = r.rect->axis(QCPAxis::atBottom);
    const double rect_h = std::max(1, r.rect->height());
    constexpr double kGapPx = 4;
    std::vector<double> row_ends_px;  // right edge of the last label in each row
    for (QCPItemText* label : r.event_labels) {
      // The box the label is drawn in (text and padding), as its own anchors give it.
      const QPointF top_left = label->topLeft->pixelPosition();
      const QPointF bottom_right = label->bottomRight->pixelPosition();
      const double left_px = time->coordToPixel(label->position->key());
      const double width_px = bottom_right.x() - top_left.x();
      const double row_h_px = bottom_right.y() - top_left.y();
      std::size_t row = 0;
      while (row < row_ends_px.size() && left_px < row_ends_px[row] + kGapPx) ++row;
      if (row == row_ends_px.size()) row_ends_px.push_back(0);
      row_ends_px[row] = left_px + width_px;
      label->position->setCoords(label->position->key(), static_cast<double>(row) * row_h_px / rect_h);
    }
  }
}

QString LivePlots::cursor_readout(const TimeRect& r) const {
  // "t = 47.50 s  cmd 0.100  meas 0.099  ref 0.100": the values at the cursor's sample (units on
  // the axis); the time only in each plot's top rect.
  QString text;
  if (r.rect == r.plot->axisRect(0)) text = QStringLiteral("t = %1 s").arg(cursor_t_s_, 0, 'f', 2);
  auto add = [&](const QString& name, double value) {
    if (!text.isEmpty()) text += QStringLiteral("   ");
    text += name + QLatin1Char(' ') + QString::number(value, 'f', 3);
  };
  if (!buffer_.empty()) {
    const std::size_t i = buffer_.nearest_index(cursor_t_s_);
    // Velocity rects hold (measured, commanded) in drawing order; the readout says cmd first.
    std::vector<const TimeSeries*> order;
    for (const TimeSeries& s : r.series) order.push_back(&s);
    if (r.reference_row >= 0) std::reverse(order.begin(), order.end());
    for (const TimeSeries* s : order) add(s->short_name, buffer_.value(s->column, i));
  }
  if (r.reference_row >= 0 && has_reference_) {
    const std::vector<double>& ref = r.reference_row == 0 ? ref_v_mps_ : ref_w_radps_;
    auto it = std::upper_bound(ref_t_s_.begin(), ref_t_s_.end(), cursor_t_s_);
    if (it != ref_t_s_.begin()) add(tr("ref"), ref[static_cast<std::size_t>(it - ref_t_s_.begin()) - 1]);
  }
  return text;
}

void LivePlots::update_cursor_items() {
  const bool on = std::isfinite(cursor_t_s_);
  for (TimeRect& r : time_rects_) {
    r.cursor->setVisible(on);
    if (on) {
      r.cursor->point1->setCoords(cursor_t_s_, 0.0);
      r.cursor->point2->setCoords(cursor_t_s_, 1.0);
    }
    if (r.cursor_label != nullptr) {
      r.cursor_label->setVisible(on);
      if (on) {
        r.cursor_label->position->setCoords(cursor_t_s_, 0.0);
        r.cursor_label->setText(cursor_readout(r));
        // Near the right edge the label goes to the left of the line.
        const QCPRange range = r.rect->axis(QCPAxis::atBottom)->range();
        const bool right_half = cursor_t_s_ > range.lower + 0.8 * range.size();
        r.cursor_label->setPositionAlignment((right_half ? Qt::AlignRight : Qt::AlignLeft) | Qt::AlignTop);
      }
    }
  }
}

bool LivePlots::glyph_pose(double* x_m, double* y_m, double* theta_rad) const {
  if (buffer_.empty()) return false;
  const std::size_t i = std::isfinite(cursor_t_s_) ? buffer_.nearest_index(cursor_t_s_) : buffer_.size() - 1;
  *x_m = buffer_.value(Column::kX, i);
  *y_m = buffer_.value(Column::kY, i);
  *theta_rad = buffer_.value(Column::kTheta, i);
  return true;
}

void LivePlots::extend_path(QCPCurve* curve, Column cx, Column cy, PathReducer& r) {
  // Two reductions, both at the pixel scale (path_tol_m_ is half a pixel):
  // - a sample within half a pixel of the last one considered is skipped;
  // - a sample in a pixel cell the path already covers is not drawn again: the line is broken
  //   (NaN) when the path enters covered ground and joined again from the last covered sample
  //   when it leaves it. An hour of laps over the same square draws about one lap's points.
  const std::size_t n = buffer_.size();
  const auto xs = buffer_.column(cx);
  const auto ys = buffer_.column(cy);
  const double tol = path_tol_m_ > 0 ? path_tol_m_ : 1e-6;
  const double cell = 2.0 * tol;
  QVector<QCPCurveData> add;
  double next_t = curve->data()->isEmpty() ? 0.0 : (curve->data()->constEnd() - 1)->t + 1.0;
  auto emit_point = [&](double x, double y) {
    add.push_back(QCPCurveData(next_t, x, y));
    next_t += 1.0;
  };
  for (std::size_t i = r.done; i < n; ++i) {
    const double x = xs[i], y = ys[i];
    if (!std::isfinite(x) || !std::isfinite(y)) {
      r.has_last = false;
      r.broken = true;
      continue;
    }
    if (r.has_last && std::abs(x - r.last_x) < tol && std::abs(y - r.last_y) < tol) continue;
    const auto ix = static_cast<std::int64_t>(std::floor(x / cell));
    const auto iy = static_cast<std::int64_t>(std::floor(y / cell));
    const std::uint64_t key =
        (static_cast<std::uint64_t>(ix) << 32) ^ (static_cast<std::uint64_t>(iy) & 0xffffffffu);
    const bool fresh = r.cells.insert(key).second;
    if (fresh) {
      if (r.broken) {
        if (!add.isEmpty() || !curve->data()->isEmpty()) emit_point(kNaN, kNaN);
        if (r.has_last) emit_point(r.last_x, r.last_y);  // join from where the covered stretch ended
        r.broken = false;
      }
      emit_point(x, y);
    } else if (!r.broken) {
      emit_point(x, y);  // into the covered ground, then stop drawing
      r.broken = true;
    }
    r.last_x = x;
    r.last_y = y;
    r.has_last = true;
  }
  r.done = n;
  if (!add.isEmpty()) curve->data()->add(add, true);
}

void LivePlots::refresh_xy() {
  xy_dirty_ = false;
  QCPAxisRect* rect = xy_->axisRect(0);
  const std::size_t n = buffer_.size();
  // Box of everything drawn: reference path, robot path, telemetry reference.
  double x_lo = ref_x_lo_, x_hi = ref_x_hi_, y_lo = ref_y_lo_, y_hi = ref_y_hi_;
  if (!has_reference_) {
    x_lo = y_lo = std::numeric_limits<double>::infinity();
    x_hi = y_hi = -x_lo;
  }
  auto grow = [&](Column cx, Column cy) {
    const auto [a, b] = buffer_.min_max(cx, 0, n);
    const auto [c, d] = buffer_.min_max(cy, 0, n);
    x_lo = std::min(x_lo, a);
    x_hi = std::max(x_hi, b);
    y_lo = std::min(y_lo, c);
    y_hi = std::max(y_hi, d);
  };
  grow(Column::kX, Column::kY);
  if (!has_reference_) grow(Column::kRefX, Column::kRefY);
  if (!(x_lo <= x_hi)) {
    x_lo = y_lo = -1.0;
    x_hi = y_hi = 1.0;
  }

  // Metres per pixel of the view about to be drawn (the layout's current axis rect size).
  layout_only(xy_);
  const double w_px = std::max(1, rect->width()), h_px = std::max(1, rect->height());
  double m_per_px = xy_m_per_px_;
  if (!xy_manual_) {
    const double span = std::max(x_hi - x_lo, y_hi - y_lo);
    const double margin = 0.06 * (span > 0 ? span : 1.0);
    m_per_px = std::max((x_hi - x_lo + 2 * margin) / w_px, (y_hi - y_lo + 2 * margin) / h_px);
  }

  // Robot path (and the telemetry reference when there is no trajectory), reduced incrementally
  // (extend_path). A zoom by more than a factor two, or removed samples, start it over.
  const double tol = 0.5 * m_per_px;
  if (buffer_.generation() != path_generation_ || tol < 0.5 * path_tol_m_ || tol > 2.0 * path_tol_m_) {
    path_generation_ = buffer_.generation();
    path_tol_m_ = tol;
    robot_reducer_ = PathReducer{};
    robot_path_->data()->clear();
    ref_reducer_ = PathReducer{};
    if (!has_reference_) ref_path_->data()->clear();
  }
  extend_path(robot_path_, Column::kX, Column::kY, robot_reducer_);
  if (!has_reference_) extend_path(ref_path_, Column::kRefX, Column::kRefY, ref_reducer_);

  // Glyph: a triangle pointing along the heading, a constant size on screen.
  double gx = 0, gy = 0, gth = 0;
  if (glyph_pose(&gx, &gy, &gth)) {
    const double s = kGlyphSizePx * m_per_px;
    const double c = std::cos(gth), sn = std::sin(gth);
    const double px[4] = {gx + 1.3 * s * c, gx - 0.8 * s * c - 0.75 * s * -sn,
                          gx - 0.8 * s * c + 0.75 * s * -sn, gx + 1.3 * s * c};
    const double py[4] = {gy + 1.3 * s * sn, gy - 0.8 * s * sn - 0.75 * s * c,
                          gy - 0.8 * s * sn + 0.75 * s * c, gy + 1.3 * s * sn};
    QVector<QCPCurveData> tri;
    for (int k = 0; k < 4; ++k) tri.push_back(QCPCurveData(k, px[k], py[k]));
    glyph_->data()->set(tri, true);
    const std::size_t i = std::isfinite(cursor_t_s_) ? buffer_.nearest_index(cursor_t_s_) : n - 1;
    ref_point_->setData({static_cast<double>(buffer_.value(Column::kRefX, i))},
                        {static_cast<double>(buffer_.value(Column::kRefY, i))});
    if (!has_reference_)
      start_dot_->setData({static_cast<double>(buffer_.value(Column::kRefX, 0))},
                          {static_cast<double>(buffer_.value(Column::kRefY, 0))});
  } else {
    glyph_->data()->clear();
    ref_point_->data()->clear();
    if (!has_reference_) start_dot_->data()->clear();
  }

  const bool was = updating_;
  updating_ = true;
  xy_->setViewport(xy_->rect());
  fit_header_legend(xy_, xy_legend_);  // before the scale: the legend's rows change the rect's height
  if (!xy_manual_) {
    apply_equal_scale(*xy_, x_lo, x_hi, y_lo, y_hi);  // fits the box at equal scale and replots
  } else {
    // Keep the user's centre and scale at the current size (resize keeps metres per pixel). The
    // tick labels' widths depend on the ranges and move the rect's edges: a few passes converge.
    for (int pass = 0; pass < 3; ++pass) {
      if (pass > 0) layout_only(xy_);
      const double w = std::max(1, rect->width()), h = std::max(1, rect->height());
      rect->axis(QCPAxis::atBottom)->setRange(xy_cx_m_ - 0.5 * m_per_px * w, xy_cx_m_ + 0.5 * m_per_px * w);
      rect->axis(QCPAxis::atLeft)->setRange(xy_cy_m_ - 0.5 * m_per_px * h, xy_cy_m_ + 0.5 * m_per_px * h);
    }
    xy_->replot();
  }
  updating_ = was;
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
