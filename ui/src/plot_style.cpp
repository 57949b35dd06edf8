#include "plot_style.hpp"

#include <QBuffer>
#include <QSvgGenerator>

namespace ts::ui::plot {

QColor run_color(std::size_t i) {
  static const QColor kRunColors[] = {kBlue,   kVermillion, kBluishGreen,          kReddishPurple,
                                      kOrange, kSkyBlue,    QColor(120, 120, 120), QColor(170, 0, 0)};
  return kRunColors[i % (sizeof(kRunColors) / sizeof(kRunColors[0]))];
}

QPen pen(const QColor& color, double width, Qt::PenStyle style) {
  QPen p(color, width, style);
  p.setCapStyle(Qt::FlatCap);
  p.setJoinStyle(Qt::RoundJoin);
  return p;
}

QCPLayoutGrid* add_title_row(QCustomPlot& plot, QCPTextElement* title) {
  title->setMargins(QMargins(0, 8, 0, 4));
  plot.plotLayout()->addElement(0, 0, title);
  auto* body = new QCPLayoutGrid;
  plot.plotLayout()->addElement(1, 0, body);
  plot.plotLayout()->setRowStretchFactor(0, 0.001);
  plot.plotLayout()->setRowStretchFactor(1, 1.0);
  return body;
}

QCPRange padded_range(double lo, double hi, double min_span) {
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
  t.robot = dark ? kSkyBlue : kBlue;
  t.command = dark ? QColor(240, 170, 50) : kCommandOrange;
  t.measured = dark ? QColor(40, 190, 140) : kBluishGreen;
  t.e1 = t.robot;
  t.e2 = dark ? QColor(240, 120, 70) : kVermillion;
  t.e3 = t.measured;
  t.event = dark ? QColor(230, 150, 200) : QColor(190, 70, 150);
  return t;
}

QByteArray svg_bytes(QCustomPlot& plot, int w, int h, const QString& title, const QString& description) {
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  QSvgGenerator generator;
  generator.setOutputDevice(&buffer);
  generator.setSize(QSize(w, h));
  generator.setViewBox(QRect(0, 0, w, h));
  generator.setResolution(96);
  generator.setTitle(title);
  generator.setDescription(description);
  QCPPainter painter;
  if (!painter.begin(&generator)) return {};
  painter.setMode(QCPPainter::pmVectorized);
  painter.setMode(QCPPainter::pmNoCaching);
  plot.toPainter(&painter, w, h);
  painter.end();
  return bytes;
}

}  // namespace ts::ui::plot
