#pragma once
// Checks on what a QCustomPlot shows (test code only, header-only: the including test links
// QCustomPlot): whether its tick labels and value-axis labels can be read at the plot's size.
//
// Thread: the GUI thread. Units: pixels.

#include <algorithm>
#include <cmath>
#include <string>

#include <QFontMetricsF>
#include <QString>
#include <QStringList>

#include <qcustomplot.h>

namespace ts::test_support {

/// Replots `plot` at its size and describes every place where labels collide: two neighbouring
/// tick labels of an axis closer than a label's height (vertical axes) or than half of both
/// labels' widths (horizontal axes), and a vertical axis's label longer than its axis rect is
/// high (it runs into the next rect's). Empty when everything is legible.
inline std::string label_collisions(QCustomPlot& plot) {
  plot.replot();
  std::string out;
  const std::string name = plot.objectName().toStdString();
  for (QCPAxisRect* rect : plot.axisRects()) {
    for (QCPAxis* axis : rect->axes()) {
      if (!axis->visible()) continue;
      const bool vertical = axis->orientation() == Qt::Vertical;
      const QFontMetricsF tick_fm(axis->tickLabelFont());
      if (axis->tickLabels()) {
        const QVector<double> ticks = axis->tickVector();
        const QVector<QString> labels = axis->tickVectorLabels();
        double last_px = std::nan("");
        QString last_label;
        for (int i = 0; i < ticks.size() && i < labels.size(); ++i) {
          if (!axis->range().contains(ticks[i])) continue;
          const double px = axis->coordToPixel(ticks[i]);
          if (std::isfinite(last_px)) {
            const double need_px =
                vertical
                    ? tick_fm.height()
                    : 0.5 * (tick_fm.horizontalAdvance(labels[i]) + tick_fm.horizontalAdvance(last_label));
            if (std::abs(px - last_px) < need_px) {
              out += "\n  " + name + ": tick labels '" + last_label.toStdString() + "' and '" +
                     labels[i].toStdString() + "' are " + std::to_string(std::abs(px - last_px)) +
                     " px apart, need " + std::to_string(need_px);
            }
          }
          last_px = px;
          last_label = labels[i];
        }
      }
      if (vertical && !axis->label().isEmpty()) {
        const QFontMetricsF fm(axis->labelFont());
        double longest_px = 0;
        for (const QString& line : axis->label().split(QLatin1Char('\n')))
          longest_px = std::max(longest_px, fm.horizontalAdvance(line));
        if (longest_px > rect->outerRect().height()) {
          out += "\n  " + name + ": axis label '" + axis->label().toStdString() + "' is " +
                 std::to_string(longest_px) + " px long, its rect " +
                 std::to_string(rect->outerRect().height()) + " px high";
        }
      }
    }
  }
  return out;
}

}  // namespace ts::test_support
