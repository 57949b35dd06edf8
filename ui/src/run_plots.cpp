#include "trackstation/ui/run_plots.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

#include <QBuffer>
#include <QDir>
#include <QFileInfo>
#include <QFontMetricsF>
#include <QSaveFile>
#include <QSvgGenerator>

#include <qcustomplot.h>

#include "plot_helpers.hpp"
#include "trackstation/core/kinematics.hpp"

namespace ts::ui {
namespace {

// Okabe-Ito palette (distinct for colour-blind readers too).
const QColor kReferenceColor(40, 40, 40);
const QColor kRobotColor(0, 114, 178);     // blue
const QColor kTruthColor(204, 121, 167);   // reddish purple
const QColor kCommandColor(230, 120, 0);   // orange
const QColor kMeasuredColor(0, 158, 115);  // bluish green
const QColor kE1Color(0, 114, 178);
const QColor kE2Color(213, 94, 0);
const QColor kE3Color(0, 158, 115);
const QColor kLimitColor(200, 30, 30);
const QColor kGridColor(225, 225, 225);
const QColor kSegmentLineColor(160, 160, 160);

const char* const kFontFamily = "DejaVu Sans";

using plot::pen;
using plot::to_qvector;

// Long runs (an hour at 100 Hz is 360,000 samples) are reduced before drawing: a series with more
// than kDecimateAbove points per pixel column of the plot. Short runs are drawn as they are.
constexpr double kDecimateAbove = 2.0;

/// Min/max per pixel column: for each of `columns` equal slices of [keys.front(), keys.back()],
/// the first, lowest, highest and last sample, in time order (spikes stay visible). A non-finite
/// value is kept (once per run of them) so the graph keeps its gap.
void decimate_min_max(const std::vector<double>& keys, const std::vector<double>& values, std::size_t n,
                      int columns, QVector<double>& out_k, QVector<double>& out_v) {
  out_k.clear();
  out_v.clear();
  if (n == 0) return;
  out_k.reserve(4 * columns + 16);
  out_v.reserve(4 * columns + 16);
  const double k0 = keys.front(), k1 = keys[n - 1];
  const double scale = k1 > k0 ? columns / (k1 - k0) : 0.0;
  std::size_t first = 0, last = 0, lo = 0, hi = 0;
  bool open = false, gap = false;
  long bucket = -1;
  auto flush = [&] {
    if (!open) return;
    std::size_t idx[4] = {first, lo, hi, last};
    std::sort(idx, idx + 4);
    for (int j = 0; j < 4; ++j) {
      if (j > 0 && idx[j] == idx[j - 1]) continue;
      out_k.push_back(keys[idx[j]]);
      out_v.push_back(values[idx[j]]);
    }
    open = false;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const double v = values[i];
    if (!std::isfinite(v)) {
      flush();
      if (!gap) {
        out_k.push_back(keys[i]);
        out_v.push_back(v);
      }
      gap = true;
      continue;
    }
    gap = false;
    const long b = std::clamp(static_cast<long>((keys[i] - k0) * scale), 0L, static_cast<long>(columns));
    if (!open || b != bucket) {
      flush();
      bucket = b;
      first = last = lo = hi = i;
      open = true;
      continue;
    }
    last = i;
    if (v < values[lo]) lo = i;
    if (v > values[hi]) hi = i;
  }
  flush();
}

/// Squared distance of (px, py) from the segment (ax, ay)-(bx, by).
double segment_distance2(double px, double py, double ax, double ay, double bx, double by) {
  const double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
  double u = len2 > 0 ? ((px - ax) * dx + (py - ay) * dy) / len2 : 0.0;
  u = std::clamp(u, 0.0, 1.0);
  const double ex = px - (ax + u * dx), ey = py - (ay + u * dy);
  return ex * ex + ey * ey;
}

/// Shape-keeping path reduction for long runs: keeps the ends, every index in `keep` (segment
/// starts, sorted) and the point before each, non-finite points (gaps), and otherwise drops a point
/// when it and all points since the last kept one lie within `tolerance_m` (half a pixel) of the
/// straight line from the last kept point: first points closer than that to the last kept one,
/// then points on a straight or gently curved run (a run is at most 64 points).
void decimate_path(const std::vector<double>& x, const std::vector<double>& y, std::size_t n,
                   double tolerance_m, const std::vector<std::size_t>& keep, QVector<double>& out_x,
                   QVector<double>& out_y) {
  out_x.clear();
  out_y.clear();
  constexpr std::size_t kMaxRun = 64;
  const double tolerance2 = tolerance_m * tolerance_m;
  std::size_t next_keep = 0;
  std::size_t anchor = 0;
  bool have_anchor = false;
  std::size_t last_pushed = static_cast<std::size_t>(-1);
  auto push = [&](std::size_t i) {
    if (last_pushed == i) return;
    out_x.push_back(x[i]);
    out_y.push_back(y[i]);
    last_pushed = i;
  };
  for (std::size_t i = 0; i < n; ++i) {
    while (next_keep < keep.size() && keep[next_keep] < i) ++next_keep;
    const bool forced = i == 0 || i + 1 == n || (next_keep < keep.size() && keep[next_keep] == i) ||
                        (next_keep < keep.size() && keep[next_keep] == i + 1);
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
      if (have_anchor && i > 0) push(i - 1);
      push(i);
      have_anchor = false;
      continue;
    }
    if (!have_anchor) {
      push(i);
      anchor = i;
      have_anchor = true;
      continue;
    }
    bool fits = i - anchor <= kMaxRun;
    for (std::size_t j = anchor + 1; fits && j < i; ++j)
      fits = segment_distance2(x[j], y[j], x[anchor], y[anchor], x[i], y[i]) <= tolerance2;
    if (!fits) {
      push(i - 1);  // the run ends at the previous point
      anchor = i - 1;
    }
    if (forced) {
      push(i);
      anchor = i;
    }
  }
}

QString title_text(const char* what, const std::string& name, const std::string& settings) {
  QString s = QString::fromUtf8(what);
  if (!name.empty()) s += QString::fromUtf8(" \u2014 ") + QString::fromStdString(name);
  if (!settings.empty()) s += " (" + QString::fromStdString(settings) + ")";
  return s;
}

/// Removes everything from the plot and gives it a title row; returns the (empty) grid below it.
QCPLayoutGrid* reset_plot(QCustomPlot& plot, const QString& title) {
  plot.clearItems();
  plot.clearPlottables();
  plot.plotLayout()->clear();  // deletes axis rects, their axes and the default legend
  plot.setAutoAddPlottableToLegend(false);
  plot.setBackground(Qt::white);
  plot.setFont(QFont(kFontFamily, 10));
  plot.setPlottingHint(QCP::phFastPolylines, false);  // set again by a decimated (long) series
  plot.setAntialiasedElements(QCP::aeAll);
  plot.setNotAntialiasedElements(QCP::aeGrid | QCP::aeAxes);
  plot.plotLayout()->setRowSpacing(0);

  auto* title_element = new QCPTextElement(&plot, title, QFont(kFontFamily, 13, QFont::Bold));
  title_element->setTextColor(QColor(20, 20, 20));
  return plot::add_title_row(plot, title_element);
}

void style_axis(QCPAxis* axis, const QString& label) {
  axis->setLabel(label);
  axis->setLabelFont(QFont(kFontFamily, 11));
  axis->setTickLabelFont(QFont(kFontFamily, 10));
  axis->setBasePen(pen(QColor(60, 60, 60), 1));
  axis->setTickPen(pen(QColor(60, 60, 60), 1));
  axis->setSubTickPen(pen(QColor(60, 60, 60), 1));
  axis->setTickLengthIn(5);
  axis->setSubTickLengthIn(3);
  axis->grid()->setPen(pen(kGridColor, 1));
  axis->grid()->setSubGridVisible(false);
  axis->grid()->setZeroLinePen(pen(QColor(190, 190, 190), 1));
}

/// An axis rect with a boxed frame (top and right axes mirror bottom and left, without labels).
QCPAxisRect* new_axis_rect(QCustomPlot& plot, const QString& x_label, const QString& y_label) {
  auto* rect = new QCPAxisRect(&plot, true);
  style_axis(rect->axis(QCPAxis::atBottom), x_label);
  style_axis(rect->axis(QCPAxis::atLeft), y_label);
  for (auto type : {QCPAxis::atTop, QCPAxis::atRight}) {
    QCPAxis* a = rect->axis(type);
    a->setVisible(true);
    a->setTickLabels(false);
    a->setBasePen(pen(QColor(60, 60, 60), 1));
    a->setTickPen(pen(QColor(60, 60, 60), 1));
    a->setSubTickPen(pen(QColor(60, 60, 60), 1));
    a->setTickLengthIn(5);
    a->setSubTickLengthIn(3);
    a->grid()->setVisible(false);
  }
  // Mirror ranges and ticks onto the frame axes.
  QObject::connect(rect->axis(QCPAxis::atBottom), qOverload<const QCPRange&>(&QCPAxis::rangeChanged),
                   rect->axis(QCPAxis::atTop), qOverload<const QCPRange&>(&QCPAxis::setRange));
  QObject::connect(rect->axis(QCPAxis::atLeft), qOverload<const QCPRange&>(&QCPAxis::rangeChanged),
                   rect->axis(QCPAxis::atRight), qOverload<const QCPRange&>(&QCPAxis::setRange));
  rect->axis(QCPAxis::atTop)->setTicker(rect->axis(QCPAxis::atBottom)->ticker());
  rect->axis(QCPAxis::atRight)->setTicker(rect->axis(QCPAxis::atLeft)->ticker());
  return rect;
}

QCPLegend* new_legend(QCustomPlot& plot) {
  auto* legend = new QCPLegend;
  legend->setVisible(true);
  legend->setFont(QFont(kFontFamily, 10));
  legend->setBrush(QBrush(QColor(255, 255, 255, 225)));
  legend->setBorderPen(pen(QColor(170, 170, 170), 1));
  legend->setIconSize(28, 12);
  legend->setRowSpacing(0);
  (void)plot;
  return legend;
}

/// A legend inside the axis rect at `alignment`.
QCPLegend* inset_legend(QCustomPlot& plot, QCPAxisRect* rect, Qt::Alignment alignment) {
  QCPLegend* legend = new_legend(plot);
  rect->insetLayout()->addElement(legend, alignment);
  legend->setLayer("legend");
  return legend;
}

/// A decimated series with a dashed pen on a raster: drawn segment by segment, each segment's dashes
/// starting where the previous one's stopped (the polyline's pattern). Qt strokes one dashed
/// polyline of thousands of zigzag points as one huge polygon (a third of a second per hour-long
/// velocity plot); phFastPolylines only helps solid pens. Vector output keeps the polyline.
class DenseDashedGraph : public QCPGraph {
 public:
  using QCPGraph::QCPGraph;

 protected:
  void drawLinePlot(QCPPainter* painter, const QVector<QPointF>& lines) const override {
    if (painter->modes().testFlag(QCPPainter::pmVectorized)) {
      QCPGraph::drawLinePlot(painter, lines);
      return;
    }
    QPen p = painter->pen();
    if (p.style() == Qt::NoPen || p.color().alpha() == 0) return;
    applyDefaultAntialiasingHint(painter);
    const double unit = p.widthF() > 0 ? p.widthF() : 1.0;  // dash lengths are in pen widths
    double period = 0;
    for (const double d : p.dashPattern()) period += d;
    const double start = p.dashOffset();
    double offset = start;
    auto usable = [](const QPointF& q) { return std::isfinite(q.x()) && std::isfinite(q.y()); };
    for (int i = 1; i < lines.size(); ++i) {
      const QPointF& a = lines.at(i - 1);
      const QPointF& b = lines.at(i);
      if (!usable(a) || !usable(b)) {  // a gap: the next piece starts its pattern afresh
        offset = start;
        continue;
      }
      p.setDashOffset(offset);
      painter->setPen(p);
      painter->drawLine(a, b);
      offset += QLineF(a, b).length() / unit;
      if (period > 0) offset = std::fmod(offset, period);
    }
  }
};

QCPGraph* add_graph(QCustomPlot& plot, QCPAxisRect* rect, const std::vector<double>& keys,
                    const std::vector<double>& values, const QString& name, const QPen& graph_pen,
                    QCPGraph::LineStyle style = QCPGraph::lsLine) {
  const std::size_t n = std::min(keys.size(), values.size());
  const int columns = std::max(1, plot.width());
  const bool dense = static_cast<double>(n) > kDecimateAbove * columns;
  QCPGraph* graph = dense && graph_pen.style() != Qt::SolidLine
                        ? new DenseDashedGraph(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft))
                        : plot.addGraph(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
  if (dense) {
    QVector<double> k, v;
    decimate_min_max(keys, values, n, columns, k, v);
    graph->setData(k, v, true);
    // A dense zigzag as one wide antialiased polyline is slow in Qt's stroker: draw the segments
    // one by one (joins are invisible at this density). Short runs keep the default.
    plot.setPlottingHint(QCP::phFastPolylines, true);
    // At several samples per pixel column antialiasing only costs time (reset_plot forces it again).
    plot.setAntialiasedElement(QCP::aePlottables, false);
    graph->setAntialiased(false);
    // Several samples per pixel column: a step and a line look the same, and steps draw twice the
    // segments.
    if (style == QCPGraph::lsStepLeft || style == QCPGraph::lsStepRight) style = QCPGraph::lsLine;
  } else {
    graph->setData(to_qvector(keys), to_qvector(values), true);
  }
  graph->setName(name);
  graph->setPen(graph_pen);
  graph->setLineStyle(style);
  return graph;
}

/// A path; when it has more than kDecimateAbove points per pixel column of the plot, points closer
/// than `tolerance_m` (about half a pixel) to the last kept one are dropped, except `keep`.
QCPCurve* add_curve(QCPAxisRect* rect, const std::vector<double>& x, const std::vector<double>& y,
                    const QString& name, const QPen& curve_pen, double tolerance_m = 0.0,
                    const std::vector<std::size_t>& keep = {}) {
  auto* curve = new QCPCurve(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
  const std::size_t n = std::min(x.size(), y.size());
  const int columns = std::max(1, rect->parentPlot()->width());
  if (tolerance_m > 0.0 && static_cast<double>(n) > kDecimateAbove * columns) {
    QVector<double> dx, dy;
    decimate_path(x, y, n, tolerance_m, keep, dx, dy);
    curve->setData(dx, dy);
    rect->parentPlot()->setPlottingHint(QCP::phFastPolylines, true);  // see add_graph
  } else {
    curve->setData(to_qvector(x), to_qvector(y));
  }
  curve->setName(name);
  curve->setPen(curve_pen);
  return curve;
}

/// Point markers (no line) as a curve so they can sit in the legend.
QCPCurve* add_markers(QCPAxisRect* rect, const QVector<double>& x, const QVector<double>& y,
                      const QString& name, const QCPScatterStyle& scatter) {
  auto* curve = new QCPCurve(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
  curve->setData(x, y);
  curve->setName(name);
  curve->setLineStyle(QCPCurve::lsNone);
  curve->setScatterStyle(scatter);
  return curve;
}

/// An arrow of length `length_m` from (x, y) in direction theta: the heading glyph.
void add_heading_arrow(QCustomPlot& plot, QCPAxisRect* rect, double x, double y, double theta,
                       double length_m, const QColor& color) {
  auto* arrow = new QCPItemLine(&plot);
  arrow->setClipAxisRect(rect);
  for (QCPItemPosition* p : {arrow->start, arrow->end})
    p->setAxes(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
  arrow->start->setCoords(x, y);
  arrow->end->setCoords(x + length_m * std::cos(theta), y + length_m * std::sin(theta));
  arrow->setPen(pen(color, 2.5));
  arrow->setHead(QCPLineEnding(QCPLineEnding::esSpikeArrow, 14, 18));
}

/// Grows the box [x_lo, x_hi] x [y_lo, y_hi] to hold the tip of a heading arrow.
void include_arrow_tip(double& x_lo, double& x_hi, double& y_lo, double& y_hi, double x, double y,
                       double theta, double length_m) {
  const double tx = x + 1.15 * length_m * std::cos(theta), ty = y + 1.15 * length_m * std::sin(theta);
  x_lo = std::min(x_lo, tx);
  x_hi = std::max(x_hi, tx);
  y_lo = std::min(y_lo, ty);
  y_hi = std::max(y_hi, ty);
}

/// Light vertical lines at each segment start after the first (time plots).
void add_segment_lines(QCustomPlot& plot, QCPAxisRect* rect, const std::vector<core::SegmentSpan>& segments,
                       double t0) {
  for (const auto& segment : segments) {
    if (segment.t_start_s <= t0 + 1e-9) continue;
    auto* line = new QCPItemStraightLine(&plot);
    line->setClipAxisRect(rect);
    for (QCPItemPosition* p : {line->point1, line->point2})
      p->setAxes(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
    line->point1->setCoords(segment.t_start_s, 0.0);
    line->point2->setCoords(segment.t_start_s, 1.0);
    line->setPen(pen(kSegmentLineColor, 1, Qt::DashLine));
    line->setLayer("grid");
  }
}

std::pair<double, double> min_max(std::initializer_list<const std::vector<double>*> columns) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const auto* c : columns) {
    for (double v : *c) {
      if (!std::isfinite(v)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (!(lo <= hi)) return {-1.0, 1.0};
  return {lo, hi};
}

/// Value range with 8% headroom; a flat signal gets a visible span around it.
QCPRange padded_range(std::pair<double, double> mm, double min_span) {
  double lo = mm.first, hi = mm.second;
  double span = hi - lo;
  if (span < min_span) {
    const double mid = 0.5 * (lo + hi);
    lo = mid - 0.5 * min_span;
    hi = mid + 0.5 * min_span;
    span = min_span;
  }
  return QCPRange(lo - 0.08 * span, hi + 0.08 * span);
}

QCPRange time_range(const std::vector<double>& t) {
  if (t.empty()) return QCPRange(0, 1);
  const double t0 = t.front(), t1 = t.back();
  return t1 > t0 ? QCPRange(t0, t1) : QCPRange(t0, t0 + 1.0);
}

/// Index of the sample at or after each segment start (segment-start markers on a path).
std::vector<std::size_t> segment_start_indices(const std::vector<double>& t,
                                               const std::vector<core::SegmentSpan>& segments) {
  std::vector<std::size_t> out;
  for (const auto& s : segments) {
    auto it = std::lower_bound(t.begin(), t.end(), s.t_start_s - 1e-9);
    if (it != t.end()) out.push_back(static_cast<std::size_t>(it - t.begin()));
  }
  return out;
}

/// Stacked time plots: n axis rects sharing one time axis; returns them top to bottom.
std::vector<QCPAxisRect*> stacked_time_rects(QCustomPlot& plot, QCPLayoutGrid* body,
                                             const std::vector<QString>& y_labels, const QCPRange& t_range) {
  auto* group = new QCPMarginGroup(&plot);
  std::vector<QCPAxisRect*> rects;
  for (std::size_t i = 0; i < y_labels.size(); ++i) {
    const bool last = i + 1 == y_labels.size();
    QCPAxisRect* rect = new_axis_rect(plot, last ? QStringLiteral("t [s]") : QString(), y_labels[i]);
    rect->setMarginGroup(QCP::msLeft | QCP::msRight, group);
    if (!last) rect->axis(QCPAxis::atBottom)->setTickLabels(false);
    rect->axis(QCPAxis::atBottom)->setRange(t_range);
    body->addElement(static_cast<int>(i), 0, rect);
    if (!rects.empty()) {
      // One time axis for all: zooming or panning one moves the others (GUI).
      QObject::connect(rects.front()->axis(QCPAxis::atBottom),
                       qOverload<const QCPRange&>(&QCPAxis::rangeChanged), rect->axis(QCPAxis::atBottom),
                       qOverload<const QCPRange&>(&QCPAxis::setRange));
    }
    rects.push_back(rect);
  }
  body->setRowSpacing(6);
  return rects;
}

/// Legend column to the right of an XY axis rect: the legend at the top, a spacer below.
QCPLegend* side_legend(QCustomPlot& plot, QCPLayoutGrid* body) {
  auto* column = new QCPLayoutGrid;
  body->addElement(0, 1, column);
  body->setColumnStretchFactor(0, 1.0);
  body->setColumnStretchFactor(1, 0.001);
  body->setColumnSpacing(4);
  QCPLegend* legend = new_legend(plot);
  column->addElement(0, 0, legend);
  column->addElement(1, 0, new QCPLayoutElement(&plot));
  column->setRowStretchFactor(0, 0.001);
  column->setRowStretchFactor(1, 1.0);
  column->setMargins(QMargins(0, 12, 12, 0));
  legend->setLayer("legend");
  return legend;
}

/// A line of grey text under the side legend.
void add_side_note(QCustomPlot& plot, QCPLayoutGrid* body, const QString& text) {
  auto* note = new QCPTextElement(&plot, text, QFont(kFontFamily, 9));
  note->setTextColor(QColor(90, 90, 90));
  if (auto* column = qobject_cast<QCPLayoutGrid*>(body->element(0, 1))) {
    column->insertRow(1);
    column->addElement(1, 0, note);
    column->setRowStretchFactor(1, 0.001);
  }
}

QCPAxisRect* xy_axis_rect(QCustomPlot& plot, QCPLayoutGrid* body) {
  QCPAxisRect* rect = new_axis_rect(plot, QStringLiteral("x [m]"), QStringLiteral("y [m]"));
  body->addElement(0, 0, rect);
  return rect;
}

void add_path_markers(QCPAxisRect* rect, QCPLegend* legend, const std::vector<double>& t,
                      const std::vector<double>& x, const std::vector<double>& y,
                      const std::vector<core::SegmentSpan>& segments) {
  QVector<double> sx, sy;
  for (std::size_t i : segment_start_indices(t, segments)) {
    if (i == 0) continue;  // the start marker covers it
    sx.push_back(x[i]);
    sy.push_back(y[i]);
  }
  if (!sx.isEmpty()) {
    auto* m = add_markers(rect, sx, sy, QStringLiteral("segment start"),
                          QCPScatterStyle(QCPScatterStyle::ssDisc, kReferenceColor, kReferenceColor, 6));
    m->addToLegend(legend);
  }
}

}  // namespace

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

// ---------------------------------------------------------------------------------------------

void use_compact_style(QCustomPlot& plot) {
  const QFont tick_font(kFontFamily, 8);
  plot.setFont(tick_font);
  for (QCPLayoutElement* e : plot.plotLayout()->elements(true)) {
    if (e == nullptr) continue;
    if (auto* text = qobject_cast<QCPTextElement*>(e)) {
      const bool title = text->font().bold();
      text->setFont(title ? QFont(kFontFamily, 10, QFont::Bold) : tick_font);
      if (title) text->setMargins(QMargins(0, 4, 0, 2));
    } else if (auto* legend = qobject_cast<QCPLegend*>(e)) {
      legend->setFont(tick_font);
      legend->setIconSize(20, 10);
    } else if (auto* rect = qobject_cast<QCPAxisRect*>(e)) {
      rect->setMinimumSize(40, 24);
      // Stacked rects are short: their value labels in two lines (name, unit) so that a label is not
      // longer than its rect is high.
      const bool stacked = plot.axisRectCount() > 1;
      if (stacked) {
        QCPAxis* left = rect->axis(QCPAxis::atLeft);
        left->setLabel(left->label().replace(QStringLiteral(" ["), QStringLiteral("\n[")));
      }
      for (QCPAxis* axis : rect->axes()) {
        axis->setLabelFont(QFont(kFontFamily, stacked ? 8 : 9));
        axis->setTickLabelFont(tick_font);
        axis->setLabelPadding(2);
        axis->setTickLabelPadding(3);
      }
    }
  }
  // Legend columns beside an axis rect (side_legend): less room around them.
  for (QCPLayoutElement* e : plot.plotLayout()->elements(true)) {
    auto* grid = qobject_cast<QCPLayoutGrid*>(e);
    if (grid == nullptr || qobject_cast<QCPLegend*>(e) != nullptr || grid->elementCount() == 0) continue;
    if (qobject_cast<QCPLegend*>(grid->elementAt(0)) != nullptr && grid->columnCount() == 1)
      grid->setMargins(QMargins(0, 6, 4, 0));
  }
}

void set_xy_legend_below(QCustomPlot& plot, bool below) {
  auto* body = plot.plotLayout()->rowCount() > 1
                   ? qobject_cast<QCPLayoutGrid*>(plot.plotLayout()->element(1, 0))
                   : nullptr;
  if (body == nullptr) return;
  // The legend column (a grid whose first element is the legend): beside the rect at (0, 1) or
  // under it at (1, 0). Found by index: QCPLayoutGrid::element warns about empty cells.
  QCPLayoutGrid* column = nullptr;
  int row = -1, col = -1;
  for (int i = 0; i < body->elementCount() && column == nullptr; ++i) {
    auto* grid = qobject_cast<QCPLayoutGrid*>(body->elementAt(i));
    if (grid != nullptr && grid->elementCount() > 0 &&
        qobject_cast<QCPLegend*>(grid->elementAt(0)) != nullptr) {
      column = grid;
      body->indexToRowCol(i, row, col);
    }
  }
  if (column == nullptr) return;  // not an XY plot
  QCPLayoutGrid* beside = row == 0 && col == 1 ? column : nullptr;
  QCPLayoutGrid* under = row == 1 && col == 0 ? column : nullptr;
  auto* legend = static_cast<QCPLegend*>(column->elementAt(0));
  if (below && under == nullptr) {
    body->take(column);
    body->simplify();
    body->addElement(1, 0, column);
    body->setRowStretchFactor(0, 1.0);
    body->setRowStretchFactor(1, 0.001);
    body->setRowSpacing(2);
    column->setMargins(QMargins(4, 0, 4, 2));
    legend->setBrush(Qt::NoBrush);
    legend->setBorderPen(Qt::NoPen);
    legend->setColumnSpacing(10);
  } else if (!below && beside == nullptr) {
    body->take(column);
    body->simplify();
    body->addElement(0, 1, column);
    body->setColumnStretchFactor(0, 1.0);
    body->setColumnStretchFactor(1, 0.001);
    body->setColumnSpacing(4);
    column->setMargins(QMargins(0, 6, 4, 0));
    legend->setBrush(QBrush(QColor(255, 255, 255, 225)));
    legend->setBorderPen(pen(QColor(170, 170, 170), 1));
  }
  if (below) {
    // As many entries in a row as the plot's width holds.
    const int width_px = plot.width() - 8;
    for (int wrap = legend->itemCount(); wrap >= 1; --wrap) {
      legend->setWrap(wrap);
      legend->setFillOrder(QCPLayoutGrid::foColumnsFirst, true);
      if (legend->minimumOuterSizeHint().width() <= width_px) break;
    }
  } else {
    legend->setWrap(0);
    legend->setFillOrder(QCPLayoutGrid::foRowsFirst, true);
  }
}

void fit_tick_counts(QCustomPlot& plot) {
  plot.setViewport(plot.rect());
  const auto relayout = [&plot] {
    for (auto phase :
         {QCPLayoutElement::upPreparation, QCPLayoutElement::upMargins, QCPLayoutElement::upLayout})
      plot.plotLayout()->update(phase);
  };
  relayout();
  // Stacked time rects (stacked_time_rects) get the same inner height: the bottom one also holds
  // the time axis, so its row is given that much more.
  if (plot.axisRectCount() > 1) {
    auto* grid = qobject_cast<QCPLayoutGrid*>(plot.axisRect(0)->layout());
    int inner_px = 0, n = 0;
    for (QCPAxisRect* rect : plot.axisRects()) {
      if (rect->layout() != grid) continue;
      inner_px += rect->rect().height();
      ++n;
    }
    if (grid != nullptr && n > 1) {
      for (int row = 0; row < grid->rowCount(); ++row) {
        auto* rect = qobject_cast<QCPAxisRect*>(grid->element(row, 0));
        if (rect == nullptr) continue;
        const QMargins m = rect->margins();
        grid->setRowStretchFactor(row, std::max(1.0, inner_px / double(n) + m.top() + m.bottom()));
      }
      relayout();
    }
  }
  int time_count = -1;
  for (QCPAxisRect* rect : plot.axisRects()) {
    for (QCPAxis* axis : rect->axes()) {
      if (!axis->visible() || !axis->tickLabels()) continue;
      const bool vertical = axis->orientation() == Qt::Vertical;
      const QFontMetricsF fm(axis->tickLabelFont());
      // The ticks the ticker makes for a count, and whether their labels keep their distance: a
      // fifth of a line between two labels on a vertical axis, half a line on a horizontal one.
      const QChar format = axis->numberFormat().isEmpty() ? QLatin1Char('g') : axis->numberFormat().at(0);
      const auto legible = [&](int count) {
        axis->ticker()->setTickCount(count);
        QVector<double> ticks;
        QVector<QString> labels;
        axis->ticker()->generate(axis->range(), plot.locale(), format, axis->numberPrecision(), ticks,
                                 nullptr, &labels);
        double last_px = std::nan(""), last_w = 0;
        for (int i = 0; i < ticks.size() && i < labels.size(); ++i) {
          if (!axis->range().contains(ticks[i])) continue;
          const double px = axis->coordToPixel(ticks[i]);
          const double w = fm.horizontalAdvance(labels[i]);
          const double need = vertical ? 1.2 * fm.height() : 0.5 * (w + last_w) + 0.5 * fm.height();
          if (std::isfinite(last_px) && std::abs(px - last_px) < need) return false;
          last_px = px;
          last_w = w;
        }
        return true;
      };
      int count = 5;  // QCustomPlot's default, for a plot of any size
      while (count > 1 && !legible(count)) --count;
      axis->ticker()->setTickCount(count);
      if (axis->axisType() == QCPAxis::atBottom) time_count = count;
    }
  }
  // Stacked rects without time labels draw their grid at the labelled time axis's ticks.
  if (time_count > 0) {
    for (QCPAxisRect* rect : plot.axisRects()) {
      QCPAxis* bottom = rect->axis(QCPAxis::atBottom);
      if (bottom != nullptr && !bottom->tickLabels()) bottom->ticker()->setTickCount(time_count);
    }
  }
}

// ---------------------------------------------------------------------------------------------

bool LinkPlotData::has_data() const {
  return std::any_of(nodes.begin(), nodes.end(), [](const LinkStatSeries& n) { return !n.t_s.empty(); });
}

void configure_link_plot(QCustomPlot& plot, const LinkPlotData& data) {
  QCPLayoutGrid* body =
      reset_plot(plot, title_text("Link statistics", data.trajectory_name, data.settings_label));
  double t_lo = std::numeric_limits<double>::infinity(), t_hi = -t_lo;
  for (const LinkStatSeries& n : data.nodes) {
    for (double t : n.t_s) {
      if (!std::isfinite(t)) continue;
      t_lo = std::min(t_lo, t);
      t_hi = std::max(t_hi, t);
    }
  }
  const QCPRange tr =
      t_hi > t_lo ? QCPRange(t_lo, t_hi) : (t_lo <= t_hi ? QCPRange(t_lo, t_lo + 1.0) : QCPRange(0, 1));
  auto rects = stacked_time_rects(plot, body,
                                  {QStringLiteral("bytes/s"), QStringLiteral("frames/s"),
                                   QStringLiteral("CRC errors"), QStringLiteral("loss [%]")},
                                  tr);
  const QColor colors[] = {kRobotColor, kCommandColor, kMeasuredColor, kTruthColor};
  std::vector<const std::vector<double>*> columns[4];
  QCPLegend* legend = inset_legend(plot, rects[0], Qt::AlignTop | Qt::AlignRight);  // one for all rows
  for (std::size_t row = 0; row < 4; ++row) {
    for (std::size_t i = 0; i < data.nodes.size(); ++i) {
      const LinkStatSeries& n = data.nodes[i];
      const std::vector<double>* values[4] = {&n.bytes_per_s, &n.frames_per_s, &n.crc_errors,
                                              &n.loss_percent};
      const std::vector<double>& v = *values[row];
      if (v.empty() || n.t_s.empty()) continue;
      const std::size_t count = std::min(v.size(), n.t_s.size());
      const std::vector<double> keys(n.t_s.begin(), n.t_s.begin() + static_cast<std::ptrdiff_t>(count));
      const std::vector<double> vals(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(count));
      // CRC errors are a running count: a step; rates are per report interval: a line.
      QCPGraph* graph =
          add_graph(plot, rects[row], keys, vals, QString::fromStdString(n.node), pen(colors[i % 4], 1.8),
                    row == 2 ? QCPGraph::lsStepLeft : QCPGraph::lsLine);
      bool named = false;  // one legend entry per node (same colour in every row)
      for (int k = 0; k < legend->itemCount(); ++k) {
        auto* item = qobject_cast<QCPPlottableLegendItem*>(legend->item(k));
        if (item != nullptr && item->plottable()->name() == graph->name()) named = true;
      }
      if (!named) graph->addToLegend(legend);
      columns[row].push_back(&v);
    }
    std::pair<double, double> mm{0.0, 1.0};
    for (const auto* c : columns[row]) {
      for (double x : *c) {
        if (std::isfinite(x)) mm.second = std::max(mm.second, x);
      }
    }
    mm.first = 0.0;  // counts and rates: from zero
    QCPRange range = padded_range(mm, 1.0);
    range.lower = 0.0;
    range.upper += 0.25 * range.size();  // room for the legend
    rects[row]->axis(QCPAxis::atLeft)->setRange(range);
  }
  plot.setViewport(plot.rect());
  plot.replot();
}

// ---------------------------------------------------------------------------------------------

namespace {

/// A never-shown plot whose raster image is its replot's paint buffers, composited as
/// QCustomPlot::paintEvent does. (toPixmap() draws again in pmNoCaching mode, which ignores
/// phFastPolylines: it strokes a decimated hour-long series as one huge polygon, seconds per plot
/// instead of tens of milliseconds. QWidget::grab() would deliver the pending resize event first,
/// whose handler replots a second time.)
class RenderPlot final : public QCustomPlot {
 public:
  /// The image of the last replot (configure_* end with one).
  QImage composite() {
    QImage image(viewport().size(), QImage::Format_RGB32);
    image.fill(Qt::white);
    QCPPainter painter(&image);
    if (mBackgroundBrush.style() != Qt::NoBrush) painter.fillRect(viewport(), mBackgroundBrush);
    drawBackground(&painter);
    for (const QSharedPointer<QCPAbstractPaintBuffer>& buffer : mPaintBuffers) buffer->draw(&painter);
    painter.end();
    return image;
  }
};

}  // namespace

std::vector<RenderedImage> render_plot(const std::string& stem,
                                       const std::function<void(QCustomPlot&)>& configure, int w, int h,
                                       unsigned formats) {
  if (w <= 0 || h <= 0) throw std::invalid_argument("plot size must be positive");
  RenderPlot plot;
  plot.resize(w, h);
  bool replotted = false;
  QObject::connect(&plot, &QCustomPlot::afterReplot, &plot, [&replotted] { replotted = true; });
  configure(plot);
  std::vector<RenderedImage> out;
  if ((formats & kPng) != 0u) {
    const std::string file_name = stem + ".png";
    if (!replotted || plot.viewport().size() != QSize(w, h)) {  // a configure that did not end with one
      plot.setViewport(QRect(0, 0, w, h));
      plot.replot();
    }
    const QImage image = plot.composite();
    QByteArray bytes;
    QBuffer buffer(&bytes);
    buffer.open(QIODevice::WriteOnly);
    if (image.isNull() || !image.save(&buffer, "PNG")) {
      throw std::runtime_error(file_name + ": cannot render the plot to PNG");
    }
    out.push_back({file_name, bytes});
  }
  if ((formats & kSvg) != 0u) {
    const std::string file_name = stem + ".svg";
    QByteArray bytes;
    QBuffer buffer(&bytes);
    buffer.open(QIODevice::WriteOnly);
    QSvgGenerator generator;
    generator.setOutputDevice(&buffer);
    generator.setSize(QSize(w, h));
    generator.setViewBox(QRect(0, 0, w, h));
    generator.setResolution(96);  // width/height in mm that browsers show at w x h CSS pixels
    generator.setTitle(QString::fromStdString(stem));
    generator.setDescription(QStringLiteral("TrackStation plot"));
    QCPPainter painter;
    if (!painter.begin(&generator)) throw std::runtime_error(file_name + ": cannot render the plot to SVG");
    painter.setMode(QCPPainter::pmVectorized);
    painter.setMode(QCPPainter::pmNoCaching);
    plot.toPainter(&painter, w, h);
    painter.end();
    if (bytes.isEmpty()) throw std::runtime_error(file_name + ": cannot render the plot to SVG");
    out.push_back({file_name, bytes});
  }
  return out;
}

namespace {

template <typename Data>
void append_plot(std::vector<RenderedImage>& out, const char* stem,
                 void (*configure)(QCustomPlot&, const Data&), const Data& data, int w, int h,
                 unsigned formats) {
  auto images = render_plot(
      stem, [&](QCustomPlot& plot) { configure(plot, data); }, w, h, formats);
  for (auto& image : images) out.push_back(std::move(image));
}

}  // namespace

std::vector<RenderedImage> render_run_plots(const RunPlotData& data, int width_px, int height_px,
                                            unsigned formats) {
  std::vector<RenderedImage> out;
  append_plot(out, "xy", &configure_xy_plot, data, width_px, height_px, formats);
  append_plot(out, "velocities", &configure_velocity_plot, data, width_px, height_px, formats);
  append_plot(out, "errors", &configure_error_plot, data, width_px, height_px, formats);
  return out;
}

std::vector<RenderedImage> render_trajectory_plots(const TrajectoryPlotData& data, int width_px,
                                                   int height_px, unsigned formats) {
  std::vector<RenderedImage> out;
  append_plot(out, "reference_xy", &configure_reference_xy_plot, data, width_px, height_px, formats);
  append_plot(out, "feedforward", &configure_feedforward_plot, data, width_px, height_px, formats);
  return out;
}

std::vector<RenderedImage> render_link_plots(const LinkPlotData& data, int width_px, int height_px,
                                             unsigned formats) {
  std::vector<RenderedImage> out;
  if (!data.has_data()) return out;
  append_plot(out, "link", &configure_link_plot, data, width_px, height_px, formats);
  return out;
}

std::vector<std::string> write_images(const std::vector<RenderedImage>& images, const std::string& dir) {
  const QString qdir = QString::fromStdString(dir);
  if (!QDir().mkpath(qdir)) throw std::runtime_error(dir + ": cannot create the directory");
  std::vector<std::string> written;
  for (const RenderedImage& image : images) {
    const QString path = QDir(qdir).filePath(QString::fromStdString(image.file_name));
    QSaveFile file(path);
    if (!file.open(QIODevice::WriteOnly) || file.write(image.bytes) != image.bytes.size() || !file.commit()) {
      throw std::runtime_error(path.toStdString() + ": cannot write: " + file.errorString().toStdString());
    }
    written.push_back(path.toStdString());
  }
  return written;
}

std::vector<std::string> write_run_plots(const RunPlotData& data, const std::string& dir, int width_px,
                                         int height_px, unsigned formats) {
  return write_images(render_run_plots(data, width_px, height_px, formats), dir);
}

std::vector<std::string> write_trajectory_plots(const TrajectoryPlotData& data, const std::string& dir,
                                                int width_px, int height_px, unsigned formats) {
  return write_images(render_trajectory_plots(data, width_px, height_px, formats), dir);
}

}  // namespace ts::ui
