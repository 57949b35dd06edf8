#pragma once
// The plot-style kit (private to ts_ui): what every QCustomPlot of TrackStation takes its look
// from: the run plots and the report (run_plots.cpp), the compare and sweep plots
// (comparison_plots.cpp), the live plots (live_plots*.cpp) and, through the run plots, the
// designer's preview. Colours (Okabe-Ito hues, distinct for colour-blind readers), the font, pens,
// the title row, value-range padding, the screen theme from a palette, and export to SVG.
// Axes and legends come in two kinds: printed plots (white, fixed sizes, boxed axis rects) and screen
// plots (palette colours, compact type; run_plots.hpp's use_compact_style and fit_tick_counts).
//
// Thread: the thread that owns the QCustomPlot (the GUI thread, or a headless command's main thread).

#include <vector>

#include <QByteArray>
#include <QColor>
#include <QPalette>
#include <QPen>
#include <QString>
#include <QVector>

#include <qcustomplot.h>

namespace ts::ui::plot {

/// The plots' type face (bundled with every platform TrackStation runs on: fonts-dejavu).
inline const char* const kFontFamily = "DejaVu Sans";

/// Okabe-Ito hues and the neutral colours of printed plots.
inline const QColor kBlue(0, 114, 178);
inline const QColor kVermillion(213, 94, 0);
inline const QColor kBluishGreen(0, 158, 115);
inline const QColor kReddishPurple(204, 121, 167);
inline const QColor kOrange(230, 159, 0);
inline const QColor kSkyBlue(86, 180, 233);
inline const QColor kCommandOrange(230, 120, 0);  // the commanded signals
inline const QColor kReference(40, 40, 40);       // the reference: near black, dashed
inline const QColor kGrid(225, 225, 225);

/// The colour of the i-th of several overlaid runs (compare, sweep).
QColor run_color(std::size_t i);

/// A column as QCustomPlot takes it.
inline QVector<double> to_qvector(const std::vector<double>& v) {
  return QVector<double>(v.begin(), v.end());
}

/// A pen with flat caps and round joins (clean line ends at data gaps, no spikes at sharp corners).
QPen pen(const QColor& color, double width, Qt::PenStyle style = Qt::SolidLine);

/// Puts `title` in row 0 of the plot's (cleared) layout and a new grid in row 1, which takes all
/// the height the title does not need; returns that grid (the plot's body).
QCPLayoutGrid* add_title_row(QCustomPlot& plot, QCPTextElement* title);

/// [lo, hi] with 8 % headroom each side; a span under `min_span` is widened to it about its middle,
/// and an empty range (lo > hi, NaN) becomes [-min_span / 2, min_span / 2] before the headroom.
QCPRange padded_range(double lo, double hi, double min_span);

/// `a` moved towards `b` by t (0: a, 1: b).
QColor mix(const QColor& a, const QColor& b, double t);

/// The screen plots' colours for a palette: the hues above, lighter on a dark background; neutral
/// elements mixed from the palette's text and base.
struct Theme {
  QColor bg, fg, grid, subtle, reference, robot, command, measured, e1, e2, e3, event, segment, cursor;
};
Theme theme_for(const QPalette& palette);

/// The plot drawn at w x h into SVG (96 dpi, so browsers show it at w x h CSS pixels); empty when
/// it cannot be rendered.
QByteArray svg_bytes(QCustomPlot& plot, int w, int h, const QString& title, const QString& description);

// ---- printed plots (run plots, report, compare, sweep): plot_style_print.cpp ---------------------

/// Removes everything from the plot and gives it a title row; returns the (empty) grid below it.
QCPLayoutGrid* reset_plot(QCustomPlot& plot, const QString& title);

void style_axis(QCPAxis* axis, const QString& label);

/// An axis rect with a boxed frame (top and right axes mirror bottom and left, without labels).
QCPAxisRect* new_axis_rect(QCustomPlot& plot, const QString& x_label, const QString& y_label);

QCPLegend* new_legend(QCustomPlot& plot);

/// A legend inside the axis rect at `alignment`.
QCPLegend* inset_legend(QCustomPlot& plot, QCPAxisRect* rect, Qt::Alignment alignment);

// ---- screen plots (the live plots): plot_style_screen.cpp ----------------------------------------

void style_axis(QCPAxis* axis, const Theme& t);

QCPAxisRect* new_rect(QCustomPlot* plot, const QString& x_label, const QString& y_label);

QCPLegend* new_legend(QCustomPlot* plot, int wrap);

/// Places a plot's header legend so that every item shows in full at the plot's current width:
/// beside the title in as few rows as fit (at most two), else in its own rows under the title.
/// Called before every replot (the plot may have been resized); GUI thread.
void fit_header_legend(QCustomPlot* plot, QCPLegend* legend);

/// Row 0 of a plot: the title, then the legend beside it, left-aligned (a spacer takes the rest);
/// fit_header_legend() moves the legend under the title when the plot is too narrow for both.
QCPLegend* header_row(QCustomPlot* plot, const QString& title_text, int wrap);

/// Lays the header out for the plot's current width so no legend entry is clipped in a narrow
/// dock: the legend beside the title in as many columns as fit, or, when that would take more rows,
/// the legend on its own row under the title.
void fit_header(QCustomPlot* plot);

/// A vertical line at x = t_s across `rect` (y in axis-rect ratio, 0 top, 1 bottom).
QCPItemStraightLine* vertical_line(QCustomPlot* plot, QCPAxisRect* rect, double t_s);

QCPItemText* top_label(QCustomPlot* plot, QCPAxisRect* rect, double t_s, const QString& text,
                       const QColor& color);

/// The layout passes of QCustomPlot::replot without drawing, so axis rects have their final size.
void layout_only(QCustomPlot* plot);

/// Renders `plot` at w x h to PNG or SVG bytes; empty on failure.
QByteArray render_bytes(QCustomPlot* plot, bool svg, int w, int h, const QString& title);

}  // namespace ts::ui::plot
