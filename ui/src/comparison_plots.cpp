#include "trackstation/ui/comparison_plots.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <QBuffer>
#include <QFontMetrics>
#include <QImage>
#include <QPainter>

#include <qcustomplot.h>

#include "plot_style.hpp"

namespace ts::ui {
namespace {

const char* const kFont = plot::kFontFamily;
const QColor& kReference = plot::kReference;

using plot::run_color;
using plot::to_qvector;

QString title_of(const ComparisonPlotData& d, const char* what) {
  QString t = QString::fromStdString(d.trajectory_name) + ": " + what;
  if (!d.settings_label.empty()) t += " (" + QString::fromStdString(d.settings_label) + ")";
  return t;
}

}  // namespace

void configure_comparison_xy_plot(QCustomPlot& plot, const ComparisonPlotData& data) {
  QCPLayoutGrid* body = plot::reset_plot(plot, title_of(data, "paths"));
  QCPAxisRect* rect = plot::new_axis_rect(plot, "x [m]", "y [m]");
  body->addElement(0, 0, rect);
  QCPLegend* legend = plot::inset_legend(plot, rect, Qt::AlignTop | Qt::AlignRight);
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, y_lo = x_lo, y_hi = -x_lo;
  const auto grow = [&](const std::vector<double>& xs, const std::vector<double>& ys) {
    for (std::size_t i = 0; i < std::min(xs.size(), ys.size()); ++i) {
      if (!std::isfinite(xs[i]) || !std::isfinite(ys[i])) continue;
      x_lo = std::min(x_lo, xs[i]);
      x_hi = std::max(x_hi, xs[i]);
      y_lo = std::min(y_lo, ys[i]);
      y_hi = std::max(y_hi, ys[i]);
    }
  };
  auto* ref = new QCPCurve(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
  ref->setData(to_qvector(data.x_ref_m), to_qvector(data.y_ref_m));
  ref->setName("reference");
  ref->setPen(QPen(kReference, 2, Qt::DashLine));
  legend->addItem(new QCPPlottableLegendItem(legend, ref));
  grow(data.x_ref_m, data.y_ref_m);
  for (std::size_t i = 0; i < data.runs.size(); ++i) {
    const ComparisonRun& r = data.runs[i];
    auto* curve = new QCPCurve(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
    curve->setData(to_qvector(r.x_m), to_qvector(r.y_m));
    curve->setName(QString::fromStdString(r.label));
    curve->setPen(QPen(run_color(i), 1.8));
    legend->addItem(new QCPPlottableLegendItem(legend, curve));
    grow(r.x_m, r.y_m);
  }
  if (!std::isfinite(x_lo)) x_lo = y_lo = -1, x_hi = y_hi = 1;
  apply_equal_scale(plot, x_lo, x_hi, y_lo, y_hi);
}

void configure_comparison_error_plot(QCustomPlot& plot, const ComparisonPlotData& data) {
  QCPLayoutGrid* body = plot::reset_plot(plot, title_of(data, "tracking errors"));
  QCPAxisRect* top = plot::new_axis_rect(plot, "", "position error [m]");
  QCPAxisRect* bottom = plot::new_axis_rect(plot, "t [s]", "e3 [rad]");
  body->addElement(0, 0, top);
  body->addElement(1, 0, bottom);
  auto* group = new QCPMarginGroup(&plot);
  top->setMarginGroup(QCP::msLeft | QCP::msRight, group);
  bottom->setMarginGroup(QCP::msLeft | QCP::msRight, group);
  QCPLegend* legend = plot::inset_legend(plot, top, Qt::AlignTop | Qt::AlignRight);
  for (std::size_t i = 0; i < data.runs.size(); ++i) {
    const ComparisonRun& r = data.runs[i];
    QCPGraph* g = plot.addGraph(top->axis(QCPAxis::atBottom), top->axis(QCPAxis::atLeft));
    g->setData(to_qvector(r.t_s), to_qvector(r.position_error_m), true);
    g->setName(QString::fromStdString(r.label));
    g->setPen(QPen(run_color(i), 1.5));
    legend->addItem(new QCPPlottableLegendItem(legend, g));
    QCPGraph* h = plot.addGraph(bottom->axis(QCPAxis::atBottom), bottom->axis(QCPAxis::atLeft));
    h->setData(to_qvector(r.t_s), to_qvector(r.e3_rad), true);
    h->setPen(QPen(run_color(i), 1.5));
  }
  for (QCPAxisRect* rect : {top, bottom}) {
    for (QCPAxis* axis : {rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft)}) axis->rescale(true);
    // Segment starts as thin vertical lines.
    for (std::size_t s = 1; s < data.segments.size(); ++s) {
      auto* line = new QCPItemStraightLine(&plot);
      line->setClipAxisRect(rect);
      for (QCPItemPosition* p : {line->point1, line->point2})
        p->setAxes(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
      line->point1->setCoords(data.segments[s].t_start_s, 0);
      line->point2->setCoords(data.segments[s].t_start_s, 1);
      line->setPen(QPen(QColor(160, 160, 160), 1, Qt::DotLine));
    }
  }
  top->axis(QCPAxis::atLeft)->setRangeLower(0);
  bottom->axis(QCPAxis::atBottom)->setRange(top->axis(QCPAxis::atBottom)->range());
}

std::vector<RenderedImage> render_comparison_plots(const ComparisonPlotData& data, int width_px,
                                                   int height_px) {
  std::vector<RenderedImage> out;
  for (auto& image : render_plot(
           "xy", [&](QCustomPlot& p) { configure_comparison_xy_plot(p, data); }, width_px, height_px))
    out.push_back(std::move(image));
  for (auto& image : render_plot(
           "errors", [&](QCustomPlot& p) { configure_comparison_error_plot(p, data); }, width_px, height_px))
    out.push_back(std::move(image));
  return out;
}

RenderedImage render_table_png(const TableImage& table, const std::string& stem) {
  const QFont font(kFont, 11), bold(kFont, 11, QFont::Bold), title_font(kFont, 13, QFont::Bold);
  const QFontMetrics fm(font), fb(bold), ft(title_font);
  const int pad = 8, row_h = fm.height() + 2 * pad;
  std::size_t columns = 0;
  for (const auto& row : table.rows) columns = std::max(columns, row.size());
  std::vector<int> width(columns, 0);
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    for (std::size_t c = 0; c < table.rows[r].size(); ++c) {
      const QString text = QString::fromStdString(table.rows[r][c]);
      width[c] = std::max(width[c], (r == 0 ? fb : fm).horizontalAdvance(text) + 2 * pad);
    }
  }
  int total_w = 0;
  for (const int w : width) total_w += w;
  const int title_h = table.title.empty() ? 0 : ft.height() + 2 * pad;
  const int w =
      std::max(total_w, ft.horizontalAdvance(QString::fromStdString(table.title)) + 2 * pad) + 2 * pad;
  const int h = title_h + static_cast<int>(table.rows.size()) * row_h + 2 * pad;
  QImage image(w, h, QImage::Format_RGB32);
  image.fill(Qt::white);
  QPainter painter(&image);
  painter.setRenderHint(QPainter::TextAntialiasing);
  if (title_h > 0) {
    painter.setFont(title_font);
    painter.drawText(QRect(pad, pad, w - 2 * pad, ft.height()), Qt::AlignLeft | Qt::AlignVCenter,
                     QString::fromStdString(table.title));
  }
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const int y = pad + title_h + static_cast<int>(r) * row_h;
    if (r == 0)
      painter.fillRect(QRect(pad, y, total_w, row_h), QColor(235, 235, 235));
    else if (r % 2 == 0)
      painter.fillRect(QRect(pad, y, total_w, row_h), QColor(248, 248, 248));
    int x = pad;
    painter.setFont(r == 0 ? bold : font);
    for (std::size_t c = 0; c < table.rows[r].size(); ++c) {
      const Qt::Alignment align = (c == 0 ? Qt::AlignLeft : Qt::AlignRight) | Qt::AlignVCenter;
      painter.drawText(QRect(x + pad, y, width[c] - 2 * pad, row_h), align,
                       QString::fromStdString(table.rows[r][c]));
      x += width[c];
    }
    painter.setPen(QColor(200, 200, 200));
    painter.drawLine(pad, y + row_h, pad + total_w, y + row_h);
    painter.setPen(Qt::black);
  }
  painter.end();
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  const std::string file_name = stem + ".png";
  if (!image.save(&buffer, "PNG")) throw std::runtime_error(file_name + ": cannot render the table to PNG");
  return {file_name, bytes};
}

void configure_heat_map(QCustomPlot& plot, const HeatMapData& data) {
  const std::size_t nx = data.x_values.size(), ny = data.y_values.size();
  if (nx < 2 || ny < 2) throw std::invalid_argument("heat map: needs at least 2 values on each axis");
  if (data.values.size() != nx * ny) throw std::invalid_argument("heat map: values do not fill the grid");
  QCPLayoutGrid* body = plot::reset_plot(plot, QString::fromStdString(data.title));
  QCPAxisRect* rect =
      plot::new_axis_rect(plot, QString::fromStdString(data.x_label), QString::fromStdString(data.y_label));
  body->addElement(0, 0, rect);
  rect->axis(QCPAxis::atBottom)->grid()->setVisible(false);
  rect->axis(QCPAxis::atLeft)->grid()->setVisible(false);
  auto* map = new QCPColorMap(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
  map->data()->setSize(static_cast<int>(nx), static_cast<int>(ny));
  map->data()->setRange(QCPRange(data.x_values.front(), data.x_values.back()),
                        QCPRange(data.y_values.front(), data.y_values.back()));
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const double v : data.values) {
    if (!std::isfinite(v)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (hi <= lo) hi = lo + 1e-12 + std::abs(lo) * 1e-9;
  for (std::size_t iy = 0; iy < ny; ++iy) {
    for (std::size_t ix = 0; ix < nx; ++ix) {
      const double v = data.values[iy * nx + ix];
      map->data()->setCell(static_cast<int>(ix), static_cast<int>(iy), std::isfinite(v) ? v : lo);
      if (!std::isfinite(v))
        map->data()->setAlpha(static_cast<int>(ix), static_cast<int>(iy), 0);  // failed run
    }
  }
  auto* scale = new QCPColorScale(&plot);
  body->addElement(0, 1, scale);
  scale->setType(QCPAxis::atRight);
  scale->axis()->setLabel(QString::fromStdString(data.value_label));
  scale->axis()->setLabelFont(QFont(kFont, 11));
  map->setColorScale(scale);
  // Viridis-like, dark = low (for an error metric, low is good).
  QCPColorGradient gradient;
  gradient.setColorStopAt(0.0, QColor(68, 1, 84));
  gradient.setColorStopAt(0.25, QColor(59, 82, 139));
  gradient.setColorStopAt(0.5, QColor(33, 145, 140));
  gradient.setColorStopAt(0.75, QColor(94, 201, 98));
  gradient.setColorStopAt(1.0, QColor(253, 231, 37));
  map->setGradient(gradient);
  map->setInterpolate(false);
  map->setDataRange(QCPRange(lo, hi));
  auto* group = new QCPMarginGroup(&plot);
  rect->setMarginGroup(QCP::msTop | QCP::msBottom, group);
  scale->setMarginGroup(QCP::msTop | QCP::msBottom, group);
  const double dx = (data.x_values.back() - data.x_values.front()) / static_cast<double>(nx - 1);
  const double dy = (data.y_values.back() - data.y_values.front()) / static_cast<double>(ny - 1);
  rect->axis(QCPAxis::atBottom)->setRange(data.x_values.front() - dx / 2, data.x_values.back() + dx / 2);
  rect->axis(QCPAxis::atLeft)->setRange(data.y_values.front() - dy / 2, data.y_values.back() + dy / 2);
  if (data.best) {
    auto* box = new QCPItemRect(&plot);
    box->setClipAxisRect(rect);
    for (QCPItemPosition* p : {box->topLeft, box->bottomRight})
      p->setAxes(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
    box->topLeft->setCoords(data.best->first - dx / 2, data.best->second + dy / 2);
    box->bottomRight->setCoords(data.best->first + dx / 2, data.best->second - dy / 2);
    box->setPen(QPen(QColor(230, 30, 30), 2.5));
  }
}

RenderedImage render_heat_map(const HeatMapData& data, const std::string& stem, int width_px, int height_px) {
  auto images = render_plot(
      stem, [&](QCustomPlot& p) { configure_heat_map(p, data); }, width_px, height_px);
  return images.front();
}

}  // namespace ts::ui
