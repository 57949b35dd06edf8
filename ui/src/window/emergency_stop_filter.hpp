#pragma once
// The emergency stop's keyboard path (private to ts_gui): an application-wide event filter, so it
// works whatever has focus (docks, plots, the designer's editors, a dialog). Esc always; Space
// unless a text editor has the focus. The key is consumed (so it triggers once and never also
// clicks a focused button), except Esc in a modal dialog, which still closes the dialog.
//
// Thread: Qt main thread.

#include <QObject>

#include <functional>

namespace ts::ui::window {

class EmergencyStopFilter : public QObject {
 public:
  explicit EmergencyStopFilter(std::function<void()> action) : action_(std::move(action)) {}

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  std::function<void()> action_;
};

}  // namespace ts::ui::window
