#include "spin_box.hpp"

#include <QSignalBlocker>
#include <QWheelEvent>

namespace ts::ui::designer {

SpinBox::SpinBox(const char* name, double min, double max, int decimals, double step, const QString& suffix) {
  setObjectName(QString::fromLatin1(name));
  setRange(min, max);
  setDecimals(decimals);
  setSingleStep(step);
  setSuffix(suffix);
  setKeyboardTracking(false);
  setAccelerated(true);
  setFocusPolicy(Qt::StrongFocus);
  setAlignment(Qt::AlignRight);
  connect(this, &QAbstractSpinBox::editingFinished, this, [this] { ++session_; });
}

void SpinBox::set_exact(double value) {
  const QSignalBlocker block(this);
  exact_ = value;
  setValue(value);
  shown_ = this->value();
}

void SpinBox::stepBy(int steps) {
  stepping_ = true;
  QDoubleSpinBox::stepBy(steps);
  stepping_ = false;
}

void SpinBox::wheelEvent(QWheelEvent* event) {
  if (hasFocus()) {
    QDoubleSpinBox::wheelEvent(event);
  } else {
    event->ignore();
  }
}

void SpinBox::focusOutEvent(QFocusEvent* event) {
  ++session_;
  QDoubleSpinBox::focusOutEvent(event);
}

}  // namespace ts::ui::designer
