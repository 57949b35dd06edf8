// The loaded-path page (read-only): a description of the path the file gives (circle, Lissajous,
// expressions, sampled table) and the trajectory JSON the design saves as.
#include <QDir>
#include <QFontDatabase>
#include <QLabel>
#include <QPlainTextEdit>
#include <QVBoxLayout>

#include <variant>

#include "cells.hpp"
#include "page.hpp"
#include "trackstation/formats/trajectory_writer.hpp"

namespace ts::ui::designer {

namespace {

template <class... Fs>
struct Overloaded : Fs... {
  using Fs::operator()...;
};
template <class... Fs>
Overloaded(Fs...) -> Overloaded<Fs...>;

QString path_description(const formats::PathSpec& path) {
  return std::visit(
      Overloaded{
          [](const formats::CirclePathSpec& c) {
            return tr("A circle of radius %1 m about (%2, %3) m at %4 rad/s for %5 s, driven %6.")
                .arg(shown_number(c.radius_m), shown_number(c.center_x_m), shown_number(c.center_y_m),
                     shown_number(c.rate_radps), shown_number(c.duration_s),
                     c.direction == core::DrivingDirection::kReverse ? tr("in reverse") : tr("forward"));
          },
          [](const formats::LissajousPathSpec& l) {
            return tr("A Lissajous curve x = %1 sin(%2 t), y = %3 sin(%4 t) for %5 s.")
                .arg(shown_number(l.ax_m), shown_number(l.fx_radps), shown_number(l.ay_m),
                     shown_number(l.fy_radps), shown_number(l.duration_s));
          },
          [](const formats::ExpressionPathSpec& e) {
            return tr("Expressions of t from %1 s to %2 s:\nx(t) = %3\ny(t) = %4")
                .arg(shown_number(e.t_start_s), shown_number(e.t_end_s), QString::fromStdString(e.x),
                     QString::fromStdString(e.y));
          },
          [](const formats::TablePathSpec& t) {
            return tr("A sampled table (cubic spline or quintic Hermite through its rows):\n%1")
                .arg(QDir::toNativeSeparators(QString::fromStdString(t.file)));
          },
          [](const auto&) { return tr("A path of the file."); },
      },
      path);
}

class FilePage : public PresetPage {
 public:
  explicit FilePage(PageHost& host) : host_(host) {
    page_ = new QWidget;
    auto* layout = new QVBoxLayout(page_);
    layout->setContentsMargins(0, 4, 0, 0);
    note_ = new QLabel;
    note_->setObjectName(QStringLiteral("file_note"));
    note_->setWordWrap(true);
    note_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    text_ = new QPlainTextEdit;
    text_->setObjectName(QStringLiteral("file_text"));
    text_->setReadOnly(true);
    text_->setLineWrapMode(QPlainTextEdit::NoWrap);
    text_->setFont(QFontDatabase::systemFont(QFontDatabase::FixedFont));
    layout->addWidget(note_);
    layout->addWidget(text_, 1);
  }

  QWidget* widget() override { return page_; }

  void read(const Design& d) override {
    if (d.file_path) {
      note_->setText(path_description(*d.file_path));
      text_->setPlainText(QString::fromStdString(formats::trajectory_json(to_document(d, host_.json_dir()))));
    } else {
      note_->setText(tr("No loaded path."));
      text_->clear();
    }
  }

  /// The loaded path is read-only: the design keeps it.
  bool write(Design& /*d*/, std::string* /*error*/) const override { return true; }

 private:
  PageHost& host_;
  QWidget* page_{nullptr};
  QLabel* note_{nullptr};
  QPlainTextEdit* text_{nullptr};
};

}  // namespace

std::unique_ptr<PresetPage> make_file_page(PageHost& host) {
  return std::make_unique<FilePage>(host);
}

}  // namespace ts::ui::designer
