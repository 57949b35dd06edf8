#pragma once
// The run plots' parts (private to ts_ui): what run_plots.cpp, run_plots_fit.cpp and
// run_plots_output.cpp draw with: series decimated to the pixel columns (min/max per column, the
// XY path at half a pixel), graphs and curves with the kit's pens, markers, heading arrows, segment
// lines, and the printed style of plot_style.hpp's kit (title row, boxed axes, legends, padded
// value ranges).
//
// Thread: the thread that owns the QCustomPlot.

#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include <QColor>
#include <QString>
#include <QVector>

#include <qcustomplot.h>

#include "plot_style.hpp"
#include "trackstation/core/metrics.hpp"

namespace ts::ui::run_parts {

// The kit's colours (plot_style.hpp), by what they draw.
inline const QColor& kReferenceColor = plot::kReference;
inline const QColor& kRobotColor = plot::kBlue;
inline const QColor& kTruthColor = plot::kReddishPurple;
inline const QColor& kCommandColor = plot::kCommandOrange;
inline const QColor& kMeasuredColor = plot::kBluishGreen;
inline const QColor& kE1Color = plot::kBlue;
inline const QColor& kE2Color = plot::kVermillion;
inline const QColor& kE3Color = plot::kBluishGreen;
inline const QColor kLimitColor(200, 30, 30);
inline const QColor& kGridColor = plot::kGrid;
inline const QColor kSegmentLineColor(160, 160, 160);

using plot::kFontFamily;
using plot::pen;
using plot::to_qvector;

// Long runs (an hour at 100 Hz is 360,000 samples) are reduced before drawing: a series with more
// than kDecimateAbove points per pixel column of the plot. Short runs are drawn as they are.
inline constexpr double kDecimateAbove = 2.0;

/// Min/max per pixel column: for each of `columns` equal slices of [keys.front(), keys.back()],
/// the first, lowest, highest and last sample, in time order (spikes stay visible). A non-finite
/// value is kept (once per run of them) so the graph keeps its gap.
void decimate_min_max(const std::vector<double>& keys, const std::vector<double>& values, std::size_t n,
                      int columns, QVector<double>& out_k, QVector<double>& out_v);

/// Squared distance of (px, py) from the segment (ax, ay)-(bx, by).
double segment_distance2(double px, double py, double ax, double ay, double bx, double by);

/// Shape-keeping path reduction for long runs: keeps the ends, every index in `keep` (segment
/// starts, sorted) and the point before each, non-finite points (gaps), and otherwise drops a point
/// when it and all points since the last kept one lie within `tolerance_m` (half a pixel) of the
/// straight line from the last kept point: first points closer than that to the last kept one,
/// then points on a straight or gently curved run (a run is at most 64 points).
void decimate_path(const std::vector<double>& x, const std::vector<double>& y, std::size_t n,
                   double tolerance_m, const std::vector<std::size_t>& keep, QVector<double>& out_x,
                   QVector<double>& out_y);

QString title_text(const char* what, const std::string& name, const std::string& settings);

// The printed plots' axes and legends: the plot-style kit's (plot_style.hpp).
using plot::inset_legend;
using plot::new_axis_rect;
using plot::new_legend;
using plot::reset_plot;
using plot::style_axis;

QCPGraph* add_graph(QCustomPlot& plot, QCPAxisRect* rect, const std::vector<double>& keys,
                    const std::vector<double>& values, const QString& name, const QPen& graph_pen,
                    QCPGraph::LineStyle style = QCPGraph::lsLine);

/// A path; when it has more than kDecimateAbove points per pixel column of the plot, points closer
/// than `tolerance_m` (about half a pixel) to the last kept one are dropped, except `keep`.
QCPCurve* add_curve(QCPAxisRect* rect, const std::vector<double>& x, const std::vector<double>& y,
                    const QString& name, const QPen& curve_pen, double tolerance_m = 0.0,
                    const std::vector<std::size_t>& keep = {});

/// Point markers (no line) as a curve so they can sit in the legend.
QCPCurve* add_markers(QCPAxisRect* rect, const QVector<double>& x, const QVector<double>& y,
                      const QString& name, const QCPScatterStyle& scatter);

/// An arrow of length `length_m` from (x, y) in direction theta: the heading glyph.
void add_heading_arrow(QCustomPlot& plot, QCPAxisRect* rect, double x, double y, double theta,
                       double length_m, const QColor& color);

/// Grows the box [x_lo, x_hi] x [y_lo, y_hi] to hold the tip of a heading arrow.
void include_arrow_tip(double& x_lo, double& x_hi, double& y_lo, double& y_hi, double x, double y,
                       double theta, double length_m);

/// Light vertical lines at each segment start after the first (time plots).
void add_segment_lines(QCustomPlot& plot, QCPAxisRect* rect, const std::vector<core::SegmentSpan>& segments,
                       double t0);

std::pair<double, double> min_max(std::initializer_list<const std::vector<double>*> columns);

/// Value range with 8% headroom; a flat signal gets a visible span around it.
QCPRange padded_range(std::pair<double, double> mm, double min_span);

QCPRange time_range(const std::vector<double>& t);

/// Index of the sample at or after each segment start (segment-start markers on a path).
std::vector<std::size_t> segment_start_indices(const std::vector<double>& t,
                                               const std::vector<core::SegmentSpan>& segments);

/// Stacked time plots: n axis rects sharing one time axis; returns them top to bottom.
std::vector<QCPAxisRect*> stacked_time_rects(QCustomPlot& plot, QCPLayoutGrid* body,
                                             const std::vector<QString>& y_labels, const QCPRange& t_range);

/// Legend column to the right of an XY axis rect: the legend at the top, a spacer below.
QCPLegend* side_legend(QCustomPlot& plot, QCPLayoutGrid* body);

/// A line of grey text under the side legend.
void add_side_note(QCustomPlot& plot, QCPLayoutGrid* body, const QString& text);

QCPAxisRect* xy_axis_rect(QCustomPlot& plot, QCPLayoutGrid* body);

void add_path_markers(QCPAxisRect* rect, QCPLegend* legend, const std::vector<double>& t,
                      const std::vector<double>& x, const std::vector<double>& y,
                      const std::vector<core::SegmentSpan>& segments);

}  // namespace ts::ui::run_parts
