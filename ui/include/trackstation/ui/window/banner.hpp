#pragma once
// Banner: a message bar above the window's plots with optional action buttons (a device that
// vanished, a log left by a crash); hidden until show_message().
//
// Thread: the GUI thread.

#include <functional>
#include <utility>
#include <vector>

#include <QString>
#include <QWidget>

class QLabel;
class QPushButton;

namespace ts::ui::window {

/// A message bar above the plots with optional action buttons; hidden until show_message().
class Banner : public QWidget {
  Q_OBJECT
 public:
  explicit Banner(QWidget* parent = nullptr);
  void show_message(const QString& text,
                    const std::vector<std::pair<QString, std::function<void()>>>& actions = {});
  void dismiss();
  QString text() const;
  bool shown() const { return !isHidden(); }
  QPushButton* action_button(int index) const;

 private:
  QLabel* label_;
  std::vector<QPushButton*> buttons_;
};

}  // namespace ts::ui::window
