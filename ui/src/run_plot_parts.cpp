#include "run_plot_parts.hpp"

#include "trackstation/ui/run_plots.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

#include <qcustomplot.h>

#include "plot_style.hpp"
#include "trackstation/core/kinematics.hpp"

namespace ts::ui::run_parts {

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
                    QCPGraph::LineStyle style) {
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
                    const QString& name, const QPen& curve_pen, double tolerance_m,
                    const std::vector<std::size_t>& keep) {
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
  return plot::padded_range(mm.first, mm.second, min_span);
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

}  // namespace ts::ui::run_parts
