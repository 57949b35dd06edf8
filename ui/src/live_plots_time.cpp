// How the live plots follow time: the cursor, follow mode, the shared time range, zoom and pan by
// mouse and keyboard, the context menu.
#include "trackstation/ui/live_plots.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <QFileDialog>
#include <QKeyEvent>
#include <QMenu>
#include <QMessageBox>

#include <qcustomplot.h>

#include "live_plots_internal.hpp"
#include "plot_style.hpp"

#include "trackstation/ui/run_plots.hpp"

namespace ts::ui {

using namespace live;  // LivePlots' constants and the kit's names

// ---------------------------------------------------------------------------------------------
// View state.

void LivePlots::set_cursor_time(double t_s) {
  if (std::isnan(t_s) && std::isnan(cursor_t_s_)) return;
  if (t_s == cursor_t_s_) return;
  cursor_t_s_ = t_s;
  time_dirty_ = true;
  xy_dirty_ = true;
}

void LivePlots::user_set_cursor(double t_s) {
  if (!buffer_.empty()) {
    // Snap to the nearest sample inside the data, so the glyph and the line agree.
    const double lo = buffer_.t_s(0), hi = buffer_.t_s(buffer_.size() - 1);
    t_s = buffer_.t_s(buffer_.nearest_index(std::clamp(t_s, lo, hi)));
  }
  set_cursor_time(t_s);
  replot_now();
  emit cursor_time_changed(t_s);
}

void LivePlots::set_follow(bool on) {
  if (on == follow_) return;
  follow_ = on;
  if (on) time_manual_ = false;
  {
    const QSignalBlocker block(follow_button_);
    follow_button_->setChecked(on);
  }
  time_dirty_ = true;
  xy_dirty_ = true;
  emit follow_changed(on);
}

void LivePlots::set_follow_window_s(double window_s) {
  if (!(window_s > 0) || !std::isfinite(window_s)) return;
  follow_window_s_ = window_s;
  time_dirty_ = true;
}

void LivePlots::reset_view() {
  time_manual_ = false;
  xy_manual_ = false;
  for (TimeRect& r : time_rects_) {
    r.auto_value = true;
    r.rect->setRangeZoom(Qt::Horizontal);
    r.rect->setRangeDrag(Qt::Horizontal);
  }
  if (follow_) follow_window_s_ = 30.0;
  mark_all_dirty();
  replot_now();
}

void LivePlots::mark_all_dirty() {
  time_dirty_ = true;
  xy_dirty_ = true;
}

std::pair<double, double> LivePlots::data_time_range() const {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  if (!buffer_.empty()) {
    lo = buffer_.t_s(0);
    hi = buffer_.t_s(buffer_.size() - 1);
  }
  if (has_reference_) {
    lo = std::min(lo, ref_t_s_.front());
    hi = std::max(hi, ref_t_s_.back());
  }
  if (!(lo <= hi)) return {0.0, 10.0};
  if (!(hi > lo)) hi = lo + 1.0;
  return {lo, hi};
}

void LivePlots::update_time_range() {
  const auto [lo, hi] = data_time_range();
  if (follow_) {
    const double newest = buffer_.empty() ? lo : buffer_.t_s(buffer_.size() - 1);
    const double w = follow_window_s_;
    // Until the window is full the run grows from the left edge.
    const double lower = std::max(newest - w, lo);
    set_time_range(lower, lower + w * 1.02);
  } else if (!time_manual_) {
    set_time_range(lo, hi);
  }
}

void LivePlots::set_time_range(double lower, double upper) {
  const bool was = updating_;
  updating_ = true;
  for (TimeRect& r : time_rects_) r.rect->axis(QCPAxis::atBottom)->setRange(lower, upper);
  updating_ = was;
  time_lower_s_ = lower;
  time_upper_s_ = upper;
}

void LivePlots::on_time_range_changed(QCustomPlot* source, double lower, double upper) {
  (void)source;
  if (updating_) return;
  // The user zoomed (wheel) or panned (drag) one time axis: all follow.
  set_time_range(lower, upper);
  if (follow_ && !press_plot_) {
    // A wheel zoom while following sets the window and keeps following.
    follow_window_s_ = std::max(1e-3, (upper - lower) / 1.02);
    update_time_range();
  } else {
    if (follow_) {
      set_follow(false);  // a drag (pan) leaves follow mode
      drag_turned_follow_off_ = true;
    }
    time_manual_ = true;
  }
  time_dirty_ = true;
  refresh_time_data();  // before QCustomPlot's own queued replot draws the new range
  refresh_value_ranges();
  stack_event_labels();
}

void LivePlots::on_xy_range_changed() {
  if (updating_) return;
  QCPAxisRect* rect = xy_->axisRect(0);
  const QCPRange xr = rect->axis(QCPAxis::atBottom)->range();
  const QCPRange yr = rect->axis(QCPAxis::atLeft)->range();
  xy_manual_ = true;
  xy_cx_m_ = xr.center();
  xy_cy_m_ = yr.center();
  xy_m_per_px_ = xr.size() / std::max(1, rect->width());
  xy_dirty_ = true;
}

// ---------------------------------------------------------------------------------------------
// Mouse and keyboard.

QCPAxisRect* LivePlots::time_rect_at(QCustomPlot* p, const QPointF& pos) const {
  for (const TimeRect& r : time_rects_) {
    if (r.plot == p && r.rect->rect().contains(pos.toPoint())) return r.rect;
  }
  return nullptr;
}

void LivePlots::time_mouse_press(QCustomPlot* p, QMouseEvent* e) {
  press_plot_ = p;
  press_pos_ = e->position();
  dragging_cursor_ = false;
  drag_turned_follow_off_ = false;
  QCPAxisRect* rect = time_rect_at(p, e->position());
  if (rect == nullptr || e->button() != Qt::LeftButton) return;
  const bool ctrl = (e->modifiers() & Qt::ControlModifier) != 0;
  rect->setRangeDrag(ctrl ? Qt::Vertical : Qt::Horizontal);
  if (ctrl) {
    for (TimeRect& r : time_rects_) {
      if (r.rect == rect) r.auto_value = false;
    }
  }
  if (std::isfinite(cursor_t_s_)) {
    const double px = rect->axis(QCPAxis::atBottom)->coordToPixel(cursor_t_s_);
    if (std::abs(px - e->position().x()) <= kCursorGrabPx) {
      dragging_cursor_ = true;
      p->setInteraction(QCP::iRangeDrag, false);  // the axis rect sees this before it handles the press
    }
  }
}

void LivePlots::time_mouse_move(QCustomPlot* p, QMouseEvent* e) {
  if (!dragging_cursor_ || press_plot_ != p) return;
  QCPAxisRect* rect = p->axisRect(0);
  user_set_cursor(rect->axis(QCPAxis::atBottom)->pixelToCoord(e->position().x()));
}

void LivePlots::time_mouse_release(QCustomPlot* p, QMouseEvent* e) {
  const bool was_dragging_cursor = dragging_cursor_;
  dragging_cursor_ = false;
  p->setInteraction(QCP::iRangeDrag, true);
  const QPointF delta = e->position() - press_pos_;
  const bool click = press_plot_ == p && std::abs(delta.x()) + std::abs(delta.y()) < kClickSlopPx;
  press_plot_ = nullptr;
  if (e->button() != Qt::LeftButton || was_dragging_cursor || !click) return;
  if (QCPAxisRect* rect = time_rect_at(p, e->position()))
    user_set_cursor(rect->axis(QCPAxis::atBottom)->pixelToCoord(e->position().x()));
}

void LivePlots::time_wheel(QCustomPlot* p, QWheelEvent* e) {
  press_plot_ = nullptr;
  QCPAxisRect* rect = time_rect_at(p, e->position());
  if (rect == nullptr) return;
  const bool ctrl = (e->modifiers() & Qt::ControlModifier) != 0;
  rect->setRangeZoom(ctrl ? Qt::Vertical : Qt::Horizontal);
  if (ctrl) {
    for (TimeRect& r : time_rects_) {
      if (r.rect == rect) r.auto_value = false;
    }
  }
}

bool LivePlots::eventFilter(QObject* watched, QEvent* event) {
  if (watched == xy_ && event->type() == QEvent::Resize) {
    xy_dirty_ = true;
    QTimer::singleShot(0, this, [this] { refresh_xy(); });
  }
  if ((watched == velocity_ || watched == errors_) && event->type() == QEvent::Resize) time_dirty_ = true;
  if ((watched == xy_ || watched == velocity_ || watched == errors_) && event->type() == QEvent::Resize)
    fit_header(static_cast<QCustomPlot*>(watched));
  if ((watched == velocity_ || watched == errors_) && event->type() == QEvent::KeyPress && !buffer_.empty()) {
    const auto* key = static_cast<QKeyEvent*>(event);
    const std::size_t n = buffer_.size();
    std::size_t i = std::isfinite(cursor_t_s_) ? buffer_.nearest_index(cursor_t_s_) : n - 1;
    switch (key->key()) {
      case Qt::Key_Left:
        i = i > 0 ? i - 1 : 0;
        break;
      case Qt::Key_Right:
        i = std::min(i + 1, n - 1);
        break;
      case Qt::Key_Home:
        i = 0;
        break;
      case Qt::Key_End:
        i = n - 1;
        break;
      default:
        return QWidget::eventFilter(watched, event);
    }
    user_set_cursor(buffer_.t_s(i));
    return true;
  }
  return QWidget::eventFilter(watched, event);
}

void LivePlots::show_context_menu(QCustomPlot* p, const QPoint& pos) {
  QMenu menu(this);
  QAction* follow = menu.addAction(tr("Follow newest"));
  follow->setCheckable(true);
  follow->setChecked(follow_);
  QAction* reset = menu.addAction(tr("Reset view"));
  menu.addSeparator();
  QAction* exp = menu.addAction(tr("Export..."));
  QAction* chosen = menu.exec(p->mapToGlobal(pos));
  if (chosen == follow) {
    set_follow(!follow_);
    replot_now();
  } else if (chosen == reset) {
    reset_view();
  } else if (chosen == exp) {
    const QString which = p->objectName();
    const QString path = QFileDialog::getSaveFileName(this, tr("Export plot"), which + QStringLiteral(".png"),
                                                      tr("PNG image (*.png);;SVG image (*.svg)"));
    if (path.isEmpty()) return;
    QString error;
    if (!export_plot(which, path, &error)) QMessageBox::warning(this, tr("Export failed"), error);
  }
}

}  // namespace ts::ui
