#include "emergency_stop_filter.hpp"

#include <QAbstractSpinBox>
#include <QApplication>
#include <QKeyEvent>
#include <QKeySequenceEdit>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QTextEdit>
#include <QWidget>

namespace ts::ui::window {

namespace {

/// True for widgets where Space types a character.
bool is_text_editor(const QWidget* w) {
  for (; w != nullptr; w = w->parentWidget()) {
    if (qobject_cast<const QLineEdit*>(w) || qobject_cast<const QTextEdit*>(w) ||
        qobject_cast<const QPlainTextEdit*>(w) || qobject_cast<const QAbstractSpinBox*>(w) ||
        qobject_cast<const QKeySequenceEdit*>(w))
      return true;
    if (w->isWindow()) break;
  }
  return false;
}

}  // namespace

bool EmergencyStopFilter::eventFilter(QObject* watched, QEvent* event) {
  if (event->type() != QEvent::KeyPress) return false;
  auto* key = static_cast<QKeyEvent*>(event);
  if (key->isAutoRepeat() || key->modifiers() != Qt::NoModifier) return false;
  const bool esc = key->key() == Qt::Key_Escape;
  const bool space = key->key() == Qt::Key_Space;
  if (!esc && !space) return false;
  auto* widget = qobject_cast<QWidget*>(watched);
  if (widget == nullptr) return false;
  if (space && is_text_editor(QApplication::focusWidget())) return false;
  action_();
  // Esc in another window (a dialog) still closes it; everywhere else the key is the stop's.
  const QWidget* window = widget->window();
  const bool in_dialog = window != nullptr && window->isModal();
  return !(esc && in_dialog);
}

}  // namespace ts::ui::window
