// The window's banners: a message with action buttons above the plots (a device that vanished, a
// log left by a crash).
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>

#include "trackstation/ui/window/banner.hpp"

namespace ts::ui::window {

Banner::Banner(QWidget* parent) : QWidget(parent) {
  setAutoFillBackground(true);
  QPalette pal = palette();
  // A warm tint of the desktop's own window colour (readable in light and dark themes).
  const QColor base = pal.color(QPalette::Window);
  const QColor tint(0xd6, 0x9e, 0x2e);
  pal.setColor(QPalette::Window,
               QColor((base.red() * 3 + tint.red()) / 4, (base.green() * 3 + tint.green()) / 4,
                      (base.blue() * 3 + tint.blue()) / 4));
  setPalette(pal);
  auto* h = new QHBoxLayout(this);
  h->setContentsMargins(10, 6, 10, 6);
  label_ = new QLabel(this);
  label_->setWordWrap(true);
  label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  h->addWidget(label_, 1);
  hide();
}

void Banner::show_message(const QString& text,
                          const std::vector<std::pair<QString, std::function<void()>>>& actions) {
  for (QPushButton* b : buttons_) b->deleteLater();
  buttons_.clear();
  label_->setText(text);
  for (const auto& [name, action] : actions) {
    auto* b = new QPushButton(name, this);
    connect(b, &QPushButton::clicked, this, action);
    layout()->addWidget(b);
    buttons_.push_back(b);
  }
  show();
}

void Banner::dismiss() {
  hide();
}
QString Banner::text() const {
  return label_->text();
}
QPushButton* Banner::action_button(int index) const {
  return index >= 0 && index < static_cast<int>(buttons_.size()) ? buttons_[static_cast<std::size_t>(index)]
                                                                 : nullptr;
}

}  // namespace ts::ui::window
