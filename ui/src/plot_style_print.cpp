// The plot-style kit's printed plots (plot_style.hpp): the run plots, the report, the compare and sweep
// plots. White background, fixed type sizes, boxed axis rects, legends inside the axis rect.

#include <QObject>

#include "plot_style.hpp"

namespace ts::ui::plot {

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
  axis->grid()->setPen(pen(kGrid, 1));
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

}  // namespace ts::ui::plot
