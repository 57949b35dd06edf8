// The figure-eight preset: x = cx + ax sin(fx t), y = cy + ay sin(2 fx t), forward or reverse.
#include <QComboBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>

#include <cmath>
#include <numbers>

#include "page.hpp"
#include "spin_box.hpp"

namespace ts::ui::designer {

namespace {

class FigureEightPage : public PresetPage {
 public:
  explicit FigureEightPage(PageHost& host) : host_(host) {
    page_ = new QWidget;
    auto* form = new QFormLayout(page_);
    form->setContentsMargins(0, 4, 0, 0);
    ax_ = new SpinBox("eight_ax", -1000, 1000, 3, 0.1, QStringLiteral(" m"));
    ay_ = new SpinBox("eight_ay", -1000, 1000, 3, 0.1, QStringLiteral(" m"));
    fx_ = new SpinBox("eight_fx", -100, 100, 4, 0.01, QStringLiteral(" rad/s"));
    duration_ = new SpinBox("eight_duration", -1e6, 1e6, 2, 1, QStringLiteral(" s"));
    cx_ = new SpinBox("eight_cx", -1000, 1000, 3, 0.1, QStringLiteral(" m"));
    cy_ = new SpinBox("eight_cy", -1000, 1000, 3, 0.1, QStringLiteral(" m"));
    direction_ = new QComboBox;
    direction_->setObjectName(QStringLiteral("eight_direction"));
    direction_->addItem(tr("Forward"));
    direction_->addItem(tr("Reverse"));
    auto* lap = new QPushButton(tr("One lap"));
    lap->setObjectName(QStringLiteral("eight_one_lap"));
    lap->setToolTip(tr("Set the duration to one lap, 2\u03c0 / fx"));
    auto* duration_row = new QWidget;
    auto* duration_layout = new QHBoxLayout(duration_row);
    duration_layout->setContentsMargins(0, 0, 0, 0);
    duration_layout->addWidget(duration_, 1);
    duration_layout->addWidget(lap);
    auto* centre_row = new QWidget;
    auto* centre_layout = new QHBoxLayout(centre_row);
    centre_layout->setContentsMargins(0, 0, 0, 0);
    centre_layout->addWidget(cx_, 1);
    centre_layout->addWidget(cy_, 1);
    note_ = make_note();
    form->addRow(tr("Half width ax"), ax_);
    form->addRow(tr("Half height ay"), ay_);
    form->addRow(tr("Rate fx"), fx_);
    form->addRow(tr("Duration"), duration_row);
    form->addRow(tr("Centre"), centre_row);
    form->addRow(tr("Driving"), direction_);
    form->addRow(note_);
    watch(host_, ax_, kFieldEightAx, tr("Change figure-eight width"));
    watch(host_, ay_, kFieldEightAy, tr("Change figure-eight height"));
    watch(host_, fx_, kFieldEightFx, tr("Change figure-eight rate"));
    watch(host_, duration_, kFieldEightDuration, tr("Change figure-eight duration"));
    watch(host_, cx_, kFieldEightCx, tr("Change figure-eight centre"));
    watch(host_, cy_, kFieldEightCy, tr("Change figure-eight centre"));
    watch(host_, direction_, tr("Change driving direction"));
    QObject::connect(lap, &QPushButton::clicked, host_.context(), [this] {
      if (host_.refuse_while_invalid()) return;
      Design d = host_.committed();
      d.figure_eight.duration_s = 2 * std::numbers::pi / std::abs(d.figure_eight.fx_radps);
      host_.edit_to(tr("Figure eight: one lap"), d);
    });
  }

  QWidget* widget() override { return page_; }

  void read(const Design& d) override {
    const QSignalBlocker block(direction_);
    const FigureEightDesign& f = d.figure_eight;
    ax_->set_exact(f.ax_m);
    ay_->set_exact(f.ay_m);
    fx_->set_exact(f.fx_radps);
    duration_->set_exact(f.duration_s);
    cx_->set_exact(f.center_x_m);
    cy_->set_exact(f.center_y_m);
    direction_->setCurrentIndex(f.direction == core::DrivingDirection::kReverse ? 1 : 0);
    const double lap = f.fx_radps != 0 ? 2 * std::numbers::pi / std::abs(f.fx_radps) : 0.0;
    note_->setText(tr("x = cx + ax sin(fx t), y = cy + ay sin(2 fx t). One lap: %1 s, peak speed %2 m/s.")
                       .arg(QString::number(lap, 'g', 5))
                       .arg(QString::number(std::abs(f.fx_radps) * std::hypot(f.ax_m, 2 * f.ay_m), 'g', 3)));
  }

  bool write(Design& d, std::string* /*error*/) const override {
    d.figure_eight.ax_m = ax_->exact_value();
    d.figure_eight.ay_m = ay_->exact_value();
    d.figure_eight.fx_radps = fx_->exact_value();
    d.figure_eight.duration_s = duration_->exact_value();
    d.figure_eight.center_x_m = cx_->exact_value();
    d.figure_eight.center_y_m = cy_->exact_value();
    d.figure_eight.direction =
        direction_->currentIndex() == 1 ? core::DrivingDirection::kReverse : core::DrivingDirection::kForward;
    return true;
  }

 private:
  PageHost& host_;
  QWidget* page_{nullptr};
  SpinBox *ax_{nullptr}, *ay_{nullptr}, *fx_{nullptr}, *duration_{nullptr}, *cx_{nullptr}, *cy_{nullptr};
  QComboBox* direction_{nullptr};
  QLabel* note_{nullptr};
};

}  // namespace

std::unique_ptr<PresetPage> make_figure_eight_page(PageHost& host) {
  return std::make_unique<FigureEightPage>(host);
}

}  // namespace ts::ui::designer
