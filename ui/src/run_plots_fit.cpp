// The screen style of the run plots (compact type, the XY legend below or beside) and the kit's
// tick fitting: as many ticks as the axis has room for (use_compact_style, fit_tick_counts).
#include "trackstation/ui/run_plots.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

#include <QFontMetricsF>

#include <qcustomplot.h>

#include "plot_style.hpp"
#include "run_plot_parts.hpp"
#include "trackstation/core/kinematics.hpp"

namespace ts::ui {

using namespace run_parts;  // the run plots are drawn with their parts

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

}  // namespace ts::ui
