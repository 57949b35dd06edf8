#pragma once
// The designer's spin box (private to ts_ui): remembers the exact value it was set to (its display
// rounds to `decimals`), commits typed text on Enter or focus loss only, counts "drag sessions"
// (steps by arrows, keys or wheel until editing finishes) so the undo stack can merge them, and
// ignores the mouse wheel unless it has focus (scrolling the editor panel must not change values).
//
// Thread: Qt main thread.

#include <QDoubleSpinBox>

namespace ts::ui::designer {

class SpinBox : public QDoubleSpinBox {
 public:
  SpinBox(const char* name, double min, double max, int decimals, double step, const QString& suffix);
  /// Shows `value` (rounded) without a valueChanged signal and keeps it exactly.
  void set_exact(double value);
  /// True when the user changed the shown value since set_exact.
  bool changed() const { return value() != shown_; }
  /// The exact value while the shown one is unchanged, else what is shown.
  double exact_value() const { return changed() ? value() : exact_; }
  /// True while a step (arrow, key, wheel) changes the value.
  bool stepping() const { return stepping_; }
  /// The drag session: incremented when editing finishes or focus leaves.
  int session() const { return session_; }
  void stepBy(int steps) override;

 protected:
  void wheelEvent(QWheelEvent* event) override;
  void focusOutEvent(QFocusEvent* event) override;

 private:
  double exact_{0};
  double shown_{0};
  bool stepping_{false};
  int session_{0};
};

}  // namespace ts::ui::designer
