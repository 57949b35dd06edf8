// The segment-list preset: straights (by duration or distance), arcs, turns in place and heading
// changes in a table, one row a segment; the row's type is a combo box in its first cell.
#include <QAction>
#include <QComboBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QMenu>
#include <QPushButton>
#include <QSignalBlocker>
#include <QTableWidget>
#include <QToolButton>
#include <QVBoxLayout>

#include <cmath>
#include <variant>

#include "cells.hpp"
#include "page.hpp"

namespace ts::ui::designer {

namespace {

using formats::AngleValue;
using formats::ArcSpec;
using formats::HeadingChangeSpec;
using formats::SegmentSpec;
using formats::StraightSpec;
using formats::TurnSpec;

enum SegmentColumn : int {
  kColType,
  kColV,
  kColOmega,
  kColDuration,
  kColDistance,
  kColAngle,
  kColRate,
  kColCount
};

template <class... Fs>
struct Overloaded : Fs... {
  using Fs::operator()...;
};
template <class... Fs>
Overloaded(Fs...) -> Overloaded<Fs...>;

const char* segment_label(std::size_t type) {
  static constexpr const char* kLabels[] = {"Straight", "Arc", "Turn in place", "Heading change"};
  return kLabels[type];
}

/// A segment of another type that keeps what it can of `from` (speed, duration, angle).
SegmentSpec convert_segment(const SegmentSpec& from, int type) {
  double v = 0.1;
  double duration = 5.0;
  AngleValue angle = AngleValue::from_deg(90);
  std::visit(Overloaded{
                 [&](const StraightSpec& s) {
                   if (s.v_mps != 0.0) v = s.v_mps;
                   duration = s.duration();
                 },
                 [&](const ArcSpec& s) {
                   if (s.v_mps != 0.0) v = s.v_mps;
                   duration = s.duration_s;
                 },
                 [&](const TurnSpec& s) { angle = s.angle; },
                 [&](const HeadingChangeSpec& s) {
                   if (s.delta.value != 0.0) angle = s.delta;
                 },
             },
             from);
  if (!(duration > 0.0) || !std::isfinite(duration)) duration = 5.0;
  switch (type) {
    case 0:
      return StraightSpec{v, duration, 0.0, false};
    case 1:
      return ArcSpec{v, 0.2, duration};
    case 2:
      return TurnSpec{angle, 0.5};
    default:
      return HeadingChangeSpec{angle};
  }
}

SegmentSpec new_segment(int type) {
  switch (type) {
    case 0:
      return StraightSpec{0.1, 0.0, 1.0, true};
    case 1:
      return ArcSpec{0.1, 0.2, 7.853981633974483};
    case 2:
      return TurnSpec{AngleValue::from_deg(90), 0.5};
    default:
      return HeadingChangeSpec{AngleValue::from_deg(90)};
  }
}

class SegmentPage : public PresetPage {
 public:
  explicit SegmentPage(PageHost& host) : host_(host) {
    page_ = new QWidget;
    auto* layout = new QVBoxLayout(page_);
    layout->setContentsMargins(0, 4, 0, 0);
    table_ = new QTableWidget(0, kColCount);
    table_->setObjectName(QStringLiteral("segment_table"));
    table_->setHorizontalHeaderLabels({tr("segment"), tr("v\n[m/s]"), tr("\u03c9\n[rad/s]"),
                                       tr("duration\n[s]"), tr("distance\n[m]"), tr("angle\n[\u00b0]"),
                                       tr("rate\n[rad/s]")});
    table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Interactive);
    table_->horizontalHeader()->setMinimumSectionSize(40);
    table_->horizontalHeader()->setStretchLastSection(true);
    table_->setColumnWidth(kColType, 112);
    for (int c = kColV; c < kColCount; ++c) table_->setColumnWidth(c, c == kColDuration ? 74 : 58);
    table_->setWordWrap(false);
    table_->verticalHeader()->setDefaultSectionSize(26);
    table_->setSelectionBehavior(QAbstractItemView::SelectRows);
    table_->setSelectionMode(QAbstractItemView::SingleSelection);
    table_->setMinimumHeight(180);
    table_->setToolTip(tr(
        "Straight: v and its duration or distance. Arc: v, \u03c9, duration. Turn in place: angle and rate. "
        "Heading change: an instant jump of the reference heading (the paper's square corners)."));
    layout->addWidget(table_, 1);
    QObject::connect(table_, &QTableWidget::itemChanged, host_.context(), [this] {
      if (!host_.applying()) host_.edit(tr("Edit segment"));
    });

    auto* buttons = new QHBoxLayout;
    auto* add = new QToolButton;
    add->setObjectName(QStringLiteral("segment_add"));
    add->setText(tr("Add"));
    add->setPopupMode(QToolButton::InstantPopup);
    add->setToolButtonStyle(Qt::ToolButtonTextOnly);
    auto* menu = new QMenu(add);
    for (int type = 0; type < 4; ++type) {
      QAction* a = menu->addAction(tr(segment_label(static_cast<std::size_t>(type))));
      a->setObjectName(QStringLiteral("segment_add_%1").arg(type));
      QObject::connect(a, &QAction::triggered, host_.context(), [this, type] { add_segment(type); });
    }
    add->setMenu(menu);
    auto* remove = new QPushButton(tr("Remove"));
    remove->setObjectName(QStringLiteral("segment_remove"));
    auto* up = new QPushButton(tr("Up"));
    up->setObjectName(QStringLiteral("segment_up"));
    auto* down = new QPushButton(tr("Down"));
    down->setObjectName(QStringLiteral("segment_down"));
    buttons->addWidget(add);
    buttons->addWidget(remove);
    buttons->addStretch(1);
    buttons->addWidget(up);
    buttons->addWidget(down);
    layout->addLayout(buttons);
    QObject::connect(remove, &QPushButton::clicked, host_.context(), [this] { remove_segment(); });
    QObject::connect(up, &QPushButton::clicked, host_.context(), [this] { move_segment(-1); });
    QObject::connect(down, &QPushButton::clicked, host_.context(), [this] { move_segment(+1); });
  }

  QWidget* widget() override { return page_; }

  void read(const Design& d) override {
    const QSignalBlocker block(table_);
    const std::vector<SegmentSpec>& list = d.segments.segments;
    table_->setRowCount(static_cast<int>(list.size()));
    for (int r = 0; r < static_cast<int>(list.size()); ++r) {
      const SegmentSpec& spec = list[static_cast<std::size_t>(r)];
      auto* combo = qobject_cast<QComboBox*>(table_->cellWidget(r, kColType));
      if (combo == nullptr) {
        combo = new QComboBox;
        combo->setObjectName(QStringLiteral("segment_type"));
        for (std::size_t t = 0; t < 4; ++t) combo->addItem(tr(segment_label(t)));
        combo->setFrame(false);
        table_->setCellWidget(r, kColType, combo);
        QObject::connect(combo, &QComboBox::currentIndexChanged, host_.context(), [this] {
          if (!host_.applying()) host_.edit(tr("Change segment type"));
        });
      }
      {
        const QSignalBlocker block_combo(combo);
        combo->setCurrentIndex(static_cast<int>(spec.index()));
      }
      for (int c = kColV; c < kColCount; ++c) set_unused_cell(table_, r, c);
      show_segment(r, spec);
    }
  }

  bool write(Design& d, std::string* error) const override {
    const Design& committed = host_.committed();
    d.segments.segments.clear();
    for (int r = 0; r < table_->rowCount(); ++r) {
      const auto* combo = qobject_cast<const QComboBox*>(table_->cellWidget(r, kColType));
      const int type = combo != nullptr ? combo->currentIndex() : 0;
      const std::size_t ur = static_cast<std::size_t>(r);
      const SegmentSpec old =
          ur < committed.segments.segments.size() ? committed.segments.segments[ur] : new_segment(type);
      if (static_cast<int>(old.index()) != type) {  // the type was changed: keep what fits
        d.segments.segments.push_back(convert_segment(old, type));
        continue;
      }
      const std::optional<SegmentSpec> segment = read_row(r, old, error);
      if (!segment) return false;
      d.segments.segments.push_back(*segment);
    }
    return true;
  }

  void mark_refused(bool invalid) override { mark_refused_cells(table_, invalid); }

 private:
  void show_segment(int r, const SegmentSpec& spec) {
    std::visit(Overloaded{
                   [&](const StraightSpec& s) {
                     set_number_cell(table_, r, kColV, s.v_mps);
                     const double duration = s.duration();
                     const double distance = s.by_distance ? s.distance_m : std::abs(s.v_mps) * s.duration_s;
                     set_number_cell(table_, r, kColDuration, duration, true, s.by_distance);
                     set_number_cell(table_, r, kColDistance, distance, true, !s.by_distance);
                   },
                   [&](const ArcSpec& s) {
                     set_number_cell(table_, r, kColV, s.v_mps);
                     set_number_cell(table_, r, kColOmega, s.omega_radps);
                     set_number_cell(table_, r, kColDuration, s.duration_s);
                     set_number_cell(table_, r, kColDistance, std::abs(s.v_mps) * s.duration_s, false, true);
                     table_->item(r, kColDistance)->setToolTip(tr("computed: |v| \u00d7 duration"));
                   },
                   [&](const TurnSpec& s) {
                     set_angle_cell(table_, r, kColAngle, s.angle);
                     set_number_cell(table_, r, kColRate, s.rate_radps);
                     set_number_cell(table_, r, kColDuration, std::abs(s.angle.rad()) / s.rate_radps, false,
                                     true);
                     table_->item(r, kColDuration)->setToolTip(tr("computed: |angle| / rate"));
                   },
                   [&](const HeadingChangeSpec& s) { set_angle_cell(table_, r, kColAngle, s.delta); },
               },
               spec);
  }

  /// The segment of row `r`, of the type of `old` (the committed segment of that row).
  std::optional<SegmentSpec> read_row(int r, const SegmentSpec& old, std::string* error) const {
    const std::string where = "Segments, row " + std::to_string(r + 1) + " (" +
                              QString::fromLatin1(segment_label(old.index())).toLower().toStdString() + "), ";
    const auto number = [&](int column, const char* field) {
      return read_cell(table_->item(r, column), where + field, error);
    };
    switch (old.index()) {
      case 0: {
        const auto& s = std::get<StraightSpec>(old);
        const auto v = number(kColV, "v");
        if (!v) return std::nullopt;
        const bool duration_changed = cell_changed(table_->item(r, kColDuration));
        const bool distance_changed = cell_changed(table_->item(r, kColDistance));
        bool by_distance = s.by_distance;
        if (by_distance && duration_changed && !distance_changed) by_distance = false;
        if (!by_distance && distance_changed && !duration_changed) by_distance = true;
        StraightSpec out{*v, 0.0, 0.0, by_distance};
        if (by_distance) {
          const auto distance = number(kColDistance, "distance");
          if (!distance) return std::nullopt;
          out.distance_m = *distance;
        } else {
          const auto duration = number(kColDuration, "duration");
          if (!duration) return std::nullopt;
          out.duration_s = *duration;
        }
        return out;
      }
      case 1: {
        const auto v = number(kColV, "v");
        if (!v) return std::nullopt;
        const auto omega = number(kColOmega, "\u03c9");
        if (!omega) return std::nullopt;
        const auto duration = number(kColDuration, "duration");
        if (!duration) return std::nullopt;
        return ArcSpec{*v, *omega, *duration};
      }
      case 2: {
        const auto angle = read_angle_cell(table_->item(r, kColAngle), where + "angle", error);
        if (!angle) return std::nullopt;
        const auto rate = number(kColRate, "rate");
        if (!rate) return std::nullopt;
        return TurnSpec{*angle, *rate};
      }
      default: {
        const auto angle = read_angle_cell(table_->item(r, kColAngle), where + "angle", error);
        if (!angle) return std::nullopt;
        return HeadingChangeSpec{*angle};
      }
    }
  }

  void add_segment(int type) {
    if (host_.refuse_while_invalid()) return;
    Design d = host_.committed();
    auto& list = d.segments.segments;
    const int current = table_->currentRow();
    const std::size_t at = current >= 0 ? static_cast<std::size_t>(current) + 1 : list.size();
    list.insert(list.begin() + static_cast<std::ptrdiff_t>(at), new_segment(type));
    d.kind = DesignKind::kSegments;
    host_.edit_to(tr("Add %1").arg(tr(segment_label(static_cast<std::size_t>(type))).toLower()), d);
    table_->setCurrentCell(static_cast<int>(at), kColType);
  }

  void remove_segment() {
    if (host_.refuse_while_invalid()) return;
    Design d = host_.committed();
    auto& list = d.segments.segments;
    if (list.empty()) return;
    const int current = table_->currentRow();
    const std::size_t at = current >= 0 ? static_cast<std::size_t>(current) : list.size() - 1;
    list.erase(list.begin() + static_cast<std::ptrdiff_t>(at));
    host_.edit_to(tr("Remove segment"), d);
  }

  void move_segment(int delta) {
    if (host_.refuse_while_invalid()) return;
    Design d = host_.committed();
    auto& list = d.segments.segments;
    const int current = table_->currentRow();
    const int target = current + delta;
    if (current < 0 || target < 0 || target >= static_cast<int>(list.size())) return;
    std::swap(list[static_cast<std::size_t>(current)], list[static_cast<std::size_t>(target)]);
    host_.edit_to(delta < 0 ? tr("Move segment up") : tr("Move segment down"), d);
    table_->setCurrentCell(target, kColType);
  }

  PageHost& host_;
  QWidget* page_{nullptr};
  QTableWidget* table_{nullptr};
};

}  // namespace

std::unique_ptr<PresetPage> make_segment_page(PageHost& host) {
  return std::make_unique<SegmentPage>(host);
}

}  // namespace ts::ui::designer
