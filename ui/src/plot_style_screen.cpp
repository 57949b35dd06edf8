// The kit's screen plots (plot_style.hpp): axes and legends in the palette's colours and compact
// type, the header row whose legend fits the width, time marks, layout without drawing, export.
#include "plot_style.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <QBuffer>

#include <qcustomplot.h>

#include "trackstation/ui/run_plots.hpp"

namespace ts::ui::plot {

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

/// The layout passes of QCustomPlot::replot without drawing, so axis rects have their final size.
void layout_only(QCustomPlot* plot) {
  plot->setViewport(plot->rect());
  for (auto phase :
       {QCPLayoutElement::upPreparation, QCPLayoutElement::upMargins, QCPLayoutElement::upLayout})
    plot->plotLayout()->update(phase);
}

/// Renders `plot` at w x h to PNG or SVG bytes; empty on failure.
QByteArray render_bytes(QCustomPlot* plot, bool svg, int w, int h, const QString& title) {
  if (svg) return plot::svg_bytes(*plot, w, h, title, QStringLiteral("TrackStation live plot"));
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  const QPixmap pixmap = plot->toPixmap(w, h, 1.0);
  if (pixmap.isNull() || !pixmap.save(&buffer, "PNG")) return {};
  return bytes;
}

}  // namespace ts::ui::plot
