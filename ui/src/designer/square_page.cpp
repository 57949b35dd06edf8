// The square preset: side, speed, corner style and radius, turning direction.
#include <QComboBox>
#include <QFormLayout>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>

#include "page.hpp"
#include "spin_box.hpp"

namespace ts::ui::designer {

namespace {

class SquarePage : public PresetPage {
 public:
  explicit SquarePage(PageHost& host) : host_(host) {
    page_ = new QWidget;
    auto* form = new QFormLayout(page_);
    form->setContentsMargins(0, 4, 0, 0);
    side_ = new SpinBox("square_side", -1000, 1000, 3, 0.1, QStringLiteral(" m"));
    speed_ = new SpinBox("square_speed", -100, 100, 3, 0.01, QStringLiteral(" m/s"));
    corners_ = new QComboBox;
    corners_->setObjectName(QStringLiteral("square_corners"));
    corners_->addItem(tr("Instant heading change (the paper's)"));
    corners_->addItem(tr("Arc of a given radius"));
    radius_ = new SpinBox("square_radius", -1000, 1000, 3, 0.05, QStringLiteral(" m"));
    direction_ = new QComboBox;
    direction_->setObjectName(QStringLiteral("square_direction"));
    direction_->addItem(tr("Left (counter-clockwise)"));
    direction_->addItem(tr("Right (clockwise)"));
    note_ = make_note();
    auto* as_segments = new QPushButton(tr("Edit as segment list"));
    as_segments->setObjectName(QStringLiteral("square_as_segments"));
    as_segments->setToolTip(tr("Copy this square into the segment editor to change single legs"));
    form->addRow(tr("Side"), side_);
    form->addRow(tr("Speed"), speed_);
    form->addRow(tr("Corners"), corners_);
    form->addRow(tr("Corner radius"), radius_);
    form->addRow(tr("Turning"), direction_);
    form->addRow(note_);
    form->addRow(QString(), as_segments);
    watch(host_, side_, kFieldSquareSide, tr("Change square side"));
    watch(host_, speed_, kFieldSquareSpeed, tr("Change square speed"));
    watch(host_, radius_, kFieldSquareRadius, tr("Change corner radius"));
    watch(host_, corners_, tr("Change corner style"));
    watch(host_, direction_, tr("Change turning direction"));
    QObject::connect(as_segments, &QPushButton::clicked, host_.context(), [this] {
      if (host_.refuse_while_invalid()) return;
      Design d = host_.committed();
      d.kind = DesignKind::kSegments;
      d.segments.segments = square_segments(d.square);
      host_.edit_to(tr("Edit the square as a segment list"), d);
    });
  }

  QWidget* widget() override { return page_; }

  void read(const Design& d) override {
    const QSignalBlocker b1(corners_), b2(direction_);
    side_->set_exact(d.square.side_m);
    speed_->set_exact(d.square.speed_mps);
    corners_->setCurrentIndex(d.square.corners == SquareCorners::kArc ? 1 : 0);
    radius_->set_exact(d.square.corner_radius_m);
    radius_->setEnabled(d.square.corners == SquareCorners::kArc);
    direction_->setCurrentIndex(d.square.clockwise ? 1 : 0);
    double lap_s = 0;
    for (const formats::SegmentSpec& s : square_segments(d.square)) lap_s += formats::segment_duration_s(s);
    note_->setText(
        d.square.corners == SquareCorners::kHeadingChange
            ? tr("From the first corner along +x of the reference start, the heading jumps by 90\u00b0 at "
                 "the "
                 "three other corners (\u03c9\u1d63 stays 0: the feedback turns the robot). One lap: %1 s.")
                  .arg(QString::number(lap_s, 'g', 4))
            : tr("Quarter circles of the corner radius at the same speed (\u03c9 = v / r). One lap: %1 s.")
                  .arg(QString::number(lap_s, 'g', 4)));
  }

  bool write(Design& d, std::string* /*error*/) const override {
    d.square.side_m = side_->exact_value();
    d.square.speed_mps = speed_->exact_value();
    d.square.corners = corners_->currentIndex() == 1 ? SquareCorners::kArc : SquareCorners::kHeadingChange;
    d.square.corner_radius_m = radius_->exact_value();
    d.square.clockwise = direction_->currentIndex() == 1;
    return true;
  }

 private:
  PageHost& host_;
  QWidget* page_{nullptr};
  SpinBox *side_{nullptr}, *speed_{nullptr}, *radius_{nullptr};
  QComboBox *corners_{nullptr}, *direction_{nullptr};
  QLabel* note_{nullptr};
};

}  // namespace

std::unique_ptr<PresetPage> make_square_page(PageHost& host) {
  return std::make_unique<SquarePage>(host);
}

}  // namespace ts::ui::designer
