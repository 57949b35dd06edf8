// What the live plots draw: the replot on the UI timer (time series decimated to pixel columns,
// value ranges, event and segment marks, the cursor readout, the XY path and the robot glyph).
#include "trackstation/ui/live_plots.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <qcustomplot.h>

#include "live_plots_internal.hpp"
#include "plot_style.hpp"

#include "trackstation/ui/run_plots.hpp"

namespace ts::ui {

using namespace live;  // LivePlots' constants and the kit's names

// ---------------------------------------------------------------------------------------------
// Drawing.

void LivePlots::on_tick() {
  if (!isVisible()) return;  // stays dirty; drawn when shown
  replot_now();
}

void LivePlots::replot_now() {
  if (buffer_.revision() != drawn_revision_) mark_all_dirty();
  if (marks_dirty_) {
    rebuild_marks();
    time_dirty_ = true;
  }
  if (time_dirty_) {
    update_time_range();
    refresh_time_data();
    refresh_value_ranges();
    stack_event_labels();
    update_cursor_items();
    velocity_->replot();
    errors_->replot();
    time_dirty_ = false;
  }
  if (xy_dirty_) refresh_xy();
  if (drawn_revision_ != buffer_.revision()) {
    drawn_revision_ = buffer_.revision();
    QString text;
    if (!buffer_.empty()) {
      text = tr("%1 samples, t = %2 s").arg(buffer_.size()).arg(buffer_.t_s(buffer_.size() - 1), 0, 'f', 2);
      if (buffer_.dropped_count() > 0)
        text += tr(", oldest %1 dropped (memory bound)").arg(buffer_.dropped_count());
      if (buffer_.rejected_count() > 0) text += tr(", %1 out of order ignored").arg(buffer_.rejected_count());
    }
    status_->setText(text);
  }
}

void LivePlots::replot_all() {
  mark_all_dirty();
  replot_now();
}

void LivePlots::refresh_time_data() {
  for (TimeRect& r : time_rects_) {
    const QCPRange range = r.rect->axis(QCPAxis::atBottom)->range();
    const int columns = std::max(16, r.rect->width() > 0 ? r.rect->width() : r.plot->width());
    for (TimeSeries& s : r.series) {
      const bool decimated = buffer_.envelope(s.column, range.lower, range.upper, columns, keys_, values_);
      QVector<QCPGraphData> points(static_cast<qsizetype>(keys_.size()));
      for (std::size_t i = 0; i < keys_.size(); ++i)
        points[static_cast<qsizetype>(i)] = QCPGraphData(keys_[i], values_[i]);
      s.graph->data()->set(points, true);
      // Decimated: a line through the envelope (steps would widen it); no antialiasing at several
      // points per pixel column (only costs time).
      s.graph->setLineStyle(decimated ? QCPGraph::lsLine : static_cast<QCPGraph::LineStyle>(s.line_style));
      s.graph->setAntialiased(!decimated);
    }
  }
}

void LivePlots::refresh_value_ranges() {
  const bool was = updating_;
  updating_ = true;
  for (TimeRect& r : time_rects_) {
    if (!r.auto_value) continue;
    const QCPRange range = r.rect->axis(QCPAxis::atBottom)->range();
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    const std::size_t i0 = buffer_.lower_index(range.lower);
    const std::size_t i1 =
        buffer_.lower_index(std::nextafter(range.upper, std::numeric_limits<double>::infinity()));
    for (const TimeSeries& s : r.series) {
      const auto [a, b] = buffer_.min_max(s.column, i0, i1);
      lo = std::min(lo, a);
      hi = std::max(hi, b);
    }
    if (r.reference != nullptr && has_reference_) {
      bool found = false;
      const QCPRange v = r.reference->getValueRange(found, QCP::sdBoth, range);
      if (found) {
        lo = std::min(lo, v.lower);
        hi = std::max(hi, v.upper);
      }
    }
    r.rect->axis(QCPAxis::atLeft)->setRange(plot::padded_range(lo, hi, r.min_span));
  }
  updating_ = was;
}

void LivePlots::rebuild_marks() {
  marks_dirty_ = false;
  const Theme t = theme_for(palette());
  for (TimeRect& r : time_rects_) {
    for (QCPAbstractItem* item : r.marks) r.plot->removeItem(item);
    r.marks.clear();
    r.event_labels.clear();
    const bool top = r.rect == r.plot->axisRect(0);
    for (const core::SegmentSpan& seg : segments_) {
      if (has_reference_ && seg.t_start_s <= ref_t_s_.front() + 1e-9) continue;
      auto* line = vertical_line(r.plot, r.rect, seg.t_start_s);
      line->setPen(pen(t.segment, 1, Qt::DashLine));
      line->setLayer(QStringLiteral("grid"));
      r.marks.push_back(line);
    }
    for (const auto& [t_s, label] : events_) {
      auto* line = vertical_line(r.plot, r.rect, t_s);
      line->setPen(pen(t.event, 1.4));
      r.marks.push_back(line);
      if (top && !label.isEmpty()) {
        r.event_labels.push_back(top_label(r.plot, r.rect, t_s, label, t.event));
        r.marks.push_back(r.event_labels.back());
      }
    }
  }
}

void LivePlots::stack_event_labels() {
  if (events_.empty()) return;
  for (QCustomPlot* p : {velocity_, errors_}) layout_only(p);  // the rects' sizes as they are drawn
  for (TimeRect& r : time_rects_) {
    if (r.event_labels.empty()) continue;
    const QCPAxis* time = r.rect->axis(QCPAxis::atBottom);
    const double rect_h = std::max(1, r.rect->height());
    constexpr double kGapPx = 4;
    std::vector<double> row_ends_px;  // right edge of the last label in each row
    for (QCPItemText* label : r.event_labels) {
      // The box the label is drawn in (text and padding), as its own anchors give it.
      const QPointF top_left = label->topLeft->pixelPosition();
      const QPointF bottom_right = label->bottomRight->pixelPosition();
      const double left_px = time->coordToPixel(label->position->key());
      const double width_px = bottom_right.x() - top_left.x();
      const double row_h_px = bottom_right.y() - top_left.y();
      std::size_t row = 0;
      while (row < row_ends_px.size() && left_px < row_ends_px[row] + kGapPx) ++row;
      if (row == row_ends_px.size()) row_ends_px.push_back(0);
      row_ends_px[row] = left_px + width_px;
      label->position->setCoords(label->position->key(), static_cast<double>(row) * row_h_px / rect_h);
    }
  }
}

QString LivePlots::cursor_readout(const TimeRect& r) const {
  // "t = 47.50 s  cmd 0.100  meas 0.099  ref 0.100": the values at the cursor's sample (units on
  // the axis); the time only in each plot's top rect.
  QString text;
  if (r.rect == r.plot->axisRect(0)) text = QStringLiteral("t = %1 s").arg(cursor_t_s_, 0, 'f', 2);
  auto add = [&](const QString& name, double value) {
    if (!text.isEmpty()) text += QStringLiteral("   ");
    text += name + QLatin1Char(' ') + QString::number(value, 'f', 3);
  };
  if (!buffer_.empty()) {
    const std::size_t i = buffer_.nearest_index(cursor_t_s_);
    // Velocity rects hold (measured, commanded) in drawing order; the readout says cmd first.
    std::vector<const TimeSeries*> order;
    for (const TimeSeries& s : r.series) order.push_back(&s);
    if (r.reference_row >= 0) std::reverse(order.begin(), order.end());
    for (const TimeSeries* s : order) add(s->short_name, buffer_.value(s->column, i));
  }
  if (r.reference_row >= 0 && has_reference_) {
    const std::vector<double>& ref = r.reference_row == 0 ? ref_v_mps_ : ref_w_radps_;
    auto it = std::upper_bound(ref_t_s_.begin(), ref_t_s_.end(), cursor_t_s_);
    if (it != ref_t_s_.begin()) add(tr("ref"), ref[static_cast<std::size_t>(it - ref_t_s_.begin()) - 1]);
  }
  return text;
}

void LivePlots::update_cursor_items() {
  const bool on = std::isfinite(cursor_t_s_);
  for (TimeRect& r : time_rects_) {
    r.cursor->setVisible(on);
    if (on) {
      r.cursor->point1->setCoords(cursor_t_s_, 0.0);
      r.cursor->point2->setCoords(cursor_t_s_, 1.0);
    }
    if (r.cursor_label != nullptr) {
      r.cursor_label->setVisible(on);
      if (on) {
        r.cursor_label->position->setCoords(cursor_t_s_, 0.0);
        r.cursor_label->setText(cursor_readout(r));
        // Near the right edge the label goes to the left of the line.
        const QCPRange range = r.rect->axis(QCPAxis::atBottom)->range();
        const bool right_half = cursor_t_s_ > range.lower + 0.8 * range.size();
        r.cursor_label->setPositionAlignment((right_half ? Qt::AlignRight : Qt::AlignLeft) | Qt::AlignTop);
      }
    }
  }
}

bool LivePlots::glyph_pose(double* x_m, double* y_m, double* theta_rad) const {
  if (buffer_.empty()) return false;
  const std::size_t i = std::isfinite(cursor_t_s_) ? buffer_.nearest_index(cursor_t_s_) : buffer_.size() - 1;
  *x_m = buffer_.value(Column::kX, i);
  *y_m = buffer_.value(Column::kY, i);
  *theta_rad = buffer_.value(Column::kTheta, i);
  return true;
}

void LivePlots::extend_path(QCPCurve* curve, Column cx, Column cy, PathReducer& r) {
  // Two reductions, both at the pixel scale (path_tol_m_ is half a pixel):
  // - a sample within half a pixel of the last one considered is skipped;
  // - a sample in a pixel cell the path already covers is not drawn again: the line is broken
  //   (NaN) when the path enters covered ground and joined again from the last covered sample
  //   when it leaves it. An hour of laps over the same square draws about one lap's points.
  const std::size_t n = buffer_.size();
  const auto xs = buffer_.column(cx);
  const auto ys = buffer_.column(cy);
  const double tol = path_tol_m_ > 0 ? path_tol_m_ : 1e-6;
  const double cell = 2.0 * tol;
  QVector<QCPCurveData> add;
  double next_t = curve->data()->isEmpty() ? 0.0 : (curve->data()->constEnd() - 1)->t + 1.0;
  auto emit_point = [&](double x, double y) {
    add.push_back(QCPCurveData(next_t, x, y));
    next_t += 1.0;
  };
  for (std::size_t i = r.done; i < n; ++i) {
    const double x = xs[i], y = ys[i];
    if (!std::isfinite(x) || !std::isfinite(y)) {
      r.has_last = false;
      r.broken = true;
      continue;
    }
    if (r.has_last && std::abs(x - r.last_x) < tol && std::abs(y - r.last_y) < tol) continue;
    const auto ix = static_cast<std::int64_t>(std::floor(x / cell));
    const auto iy = static_cast<std::int64_t>(std::floor(y / cell));
    const std::uint64_t key =
        (static_cast<std::uint64_t>(ix) << 32) ^ (static_cast<std::uint64_t>(iy) & 0xffffffffu);
    const bool fresh = r.cells.insert(key).second;
    if (fresh) {
      if (r.broken) {
        if (!add.isEmpty() || !curve->data()->isEmpty()) emit_point(kNaN, kNaN);
        if (r.has_last) emit_point(r.last_x, r.last_y);  // join from where the covered stretch ended
        r.broken = false;
      }
      emit_point(x, y);
    } else if (!r.broken) {
      emit_point(x, y);  // into the covered ground, then stop drawing
      r.broken = true;
    }
    r.last_x = x;
    r.last_y = y;
    r.has_last = true;
  }
  r.done = n;
  if (!add.isEmpty()) curve->data()->add(add, true);
}

void LivePlots::refresh_xy() {
  xy_dirty_ = false;
  QCPAxisRect* rect = xy_->axisRect(0);
  const std::size_t n = buffer_.size();
  // Box of everything drawn: reference path, robot path, telemetry reference.
  double x_lo = ref_x_lo_, x_hi = ref_x_hi_, y_lo = ref_y_lo_, y_hi = ref_y_hi_;
  if (!has_reference_) {
    x_lo = y_lo = std::numeric_limits<double>::infinity();
    x_hi = y_hi = -x_lo;
  }
  auto grow = [&](Column cx, Column cy) {
    const auto [a, b] = buffer_.min_max(cx, 0, n);
    const auto [c, d] = buffer_.min_max(cy, 0, n);
    x_lo = std::min(x_lo, a);
    x_hi = std::max(x_hi, b);
    y_lo = std::min(y_lo, c);
    y_hi = std::max(y_hi, d);
  };
  grow(Column::kX, Column::kY);
  if (!has_reference_) grow(Column::kRefX, Column::kRefY);
  if (!(x_lo <= x_hi)) {
    x_lo = y_lo = -1.0;
    x_hi = y_hi = 1.0;
  }

  // Metres per pixel of the view about to be drawn (the layout's current axis rect size).
  layout_only(xy_);
  const double w_px = std::max(1, rect->width()), h_px = std::max(1, rect->height());
  double m_per_px = xy_m_per_px_;
  if (!xy_manual_) {
    const double span = std::max(x_hi - x_lo, y_hi - y_lo);
    const double margin = 0.06 * (span > 0 ? span : 1.0);
    m_per_px = std::max((x_hi - x_lo + 2 * margin) / w_px, (y_hi - y_lo + 2 * margin) / h_px);
  }

  // Robot path (and the telemetry reference when there is no trajectory), reduced incrementally
  // (extend_path). A zoom by more than a factor two, or removed samples, start it over.
  const double tol = 0.5 * m_per_px;
  if (buffer_.generation() != path_generation_ || tol < 0.5 * path_tol_m_ || tol > 2.0 * path_tol_m_) {
    path_generation_ = buffer_.generation();
    path_tol_m_ = tol;
    robot_reducer_ = PathReducer{};
    robot_path_->data()->clear();
    ref_reducer_ = PathReducer{};
    if (!has_reference_) ref_path_->data()->clear();
  }
  extend_path(robot_path_, Column::kX, Column::kY, robot_reducer_);
  if (!has_reference_) extend_path(ref_path_, Column::kRefX, Column::kRefY, ref_reducer_);

  // Glyph: a triangle pointing along the heading, a constant size on screen.
  double gx = 0, gy = 0, gth = 0;
  if (glyph_pose(&gx, &gy, &gth)) {
    const double s = kGlyphSizePx * m_per_px;
    const double c = std::cos(gth), sn = std::sin(gth);
    const double px[4] = {gx + 1.3 * s * c, gx - 0.8 * s * c - 0.75 * s * -sn,
                          gx - 0.8 * s * c + 0.75 * s * -sn, gx + 1.3 * s * c};
    const double py[4] = {gy + 1.3 * s * sn, gy - 0.8 * s * sn - 0.75 * s * c,
                          gy - 0.8 * s * sn + 0.75 * s * c, gy + 1.3 * s * sn};
    QVector<QCPCurveData> tri;
    for (int k = 0; k < 4; ++k) tri.push_back(QCPCurveData(k, px[k], py[k]));
    glyph_->data()->set(tri, true);
    const std::size_t i = std::isfinite(cursor_t_s_) ? buffer_.nearest_index(cursor_t_s_) : n - 1;
    ref_point_->setData({static_cast<double>(buffer_.value(Column::kRefX, i))},
                        {static_cast<double>(buffer_.value(Column::kRefY, i))});
    if (!has_reference_)
      start_dot_->setData({static_cast<double>(buffer_.value(Column::kRefX, 0))},
                          {static_cast<double>(buffer_.value(Column::kRefY, 0))});
  } else {
    glyph_->data()->clear();
    ref_point_->data()->clear();
    if (!has_reference_) start_dot_->data()->clear();
  }

  const bool was = updating_;
  updating_ = true;
  xy_->setViewport(xy_->rect());
  fit_header_legend(xy_, xy_legend_);  // before the scale: the legend's rows change the rect's height
  if (!xy_manual_) {
    apply_equal_scale(*xy_, x_lo, x_hi, y_lo, y_hi);  // fits the box at equal scale and replots
  } else {
    // Keep the user's centre and scale at the current size (resize keeps metres per pixel). The
    // tick labels' widths depend on the ranges and move the rect's edges: a few passes converge.
    for (int pass = 0; pass < 3; ++pass) {
      if (pass > 0) layout_only(xy_);
      const double w = std::max(1, rect->width()), h = std::max(1, rect->height());
      rect->axis(QCPAxis::atBottom)->setRange(xy_cx_m_ - 0.5 * m_per_px * w, xy_cx_m_ + 0.5 * m_per_px * w);
      rect->axis(QCPAxis::atLeft)->setRange(xy_cy_m_ - 0.5 * m_per_px * h, xy_cy_m_ + 0.5 * m_per_px * h);
    }
    xy_->replot();
  }
  updating_ = was;
}

}  // namespace ts::ui
