// The arc-sequence preset (the paper's Section VI): a constant speed and a table of
// (until t, omega) rows; each row holds its omega from the previous row's time until its own.
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QPushButton>
#include <QSignalBlocker>
#include <QTableWidget>
#include <QVBoxLayout>

#include "cells.hpp"
#include "page.hpp"
#include "spin_box.hpp"

namespace ts::ui::designer {

namespace {

enum ArcColumn : int { kColUntil, kColArcOmega, kColLasts, kArcColCount };

class ArcSequencePage : public PresetPage {
 public:
  explicit ArcSequencePage(PageHost& host) : host_(host) {
    page_ = new QWidget;
    auto* layout = new QVBoxLayout(page_);
    layout->setContentsMargins(0, 4, 0, 0);
    auto* form = new QFormLayout;
    v_ = new SpinBox("arc_v", -100, 100, 3, 0.01, QStringLiteral(" m/s"));
    form->addRow(tr("Speed v (constant)"), v_);
    layout->addLayout(form);
    watch(host_, v_, kFieldArcV, tr("Change arc-sequence speed"));

    table_ = new QTableWidget(0, kArcColCount);
    table_->setObjectName(QStringLiteral("arc_table"));
    table_->setHorizontalHeaderLabels({tr("until t [s]"), tr("\u03c9 [rad/s]"), tr("lasts [s]")});
    table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
    table_->verticalHeader()->setDefaultSectionSize(24);
    table_->setSelectionBehavior(QAbstractItemView::SelectRows);
    table_->setSelectionMode(QAbstractItemView::SingleSelection);
    table_->setMinimumHeight(150);
    table_->setToolTip(
        tr("Each row holds its \u03c9 from the previous row's time (0 for the first) until its own"));
    layout->addWidget(table_, 1);
    QObject::connect(table_, &QTableWidget::itemChanged, host_.context(), [this] {
      if (!host_.applying()) host_.edit(tr("Edit arc-sequence row"));
    });

    auto* buttons = new QHBoxLayout;
    auto* add = new QPushButton(tr("Add row"));
    add->setObjectName(QStringLiteral("arc_add"));
    auto* remove = new QPushButton(tr("Remove row"));
    remove->setObjectName(QStringLiteral("arc_remove"));
    auto* as_segments = new QPushButton(tr("Edit as segments"));
    as_segments->setObjectName(QStringLiteral("arc_as_segments"));
    buttons->addWidget(add);
    buttons->addWidget(remove);
    buttons->addStretch(1);
    buttons->addWidget(as_segments);
    layout->addLayout(buttons);
    QObject::connect(add, &QPushButton::clicked, host_.context(), [this] { add_row(); });
    QObject::connect(remove, &QPushButton::clicked, host_.context(), [this] { remove_row(); });
    QObject::connect(as_segments, &QPushButton::clicked, host_.context(), [this] {
      if (host_.refuse_while_invalid()) return;
      Design d = host_.committed();
      d.kind = DesignKind::kSegments;
      d.segments.segments = arc_sequence_segments(d.arc_sequence);
      host_.edit_to(tr("Edit the arc sequence as segments"), d);
    });
  }

  QWidget* widget() override { return page_; }

  void read(const Design& d) override {
    const QSignalBlocker block(table_);
    v_->set_exact(d.arc_sequence.v_mps);
    const auto& rows = d.arc_sequence.rows;
    table_->setRowCount(static_cast<int>(rows.size()));
    double previous = 0.0;
    for (int r = 0; r < static_cast<int>(rows.size()); ++r) {
      const core::ArcSequenceRow& row = rows[static_cast<std::size_t>(r)];
      set_number_cell(table_, r, kColUntil, row.until_s);
      set_number_cell(table_, r, kColArcOmega, row.omega_radps);
      set_number_cell(table_, r, kColLasts, row.until_s - previous, false, true);
      table_->item(r, kColLasts)->setToolTip(tr("computed from the times"));
      previous = row.until_s;
    }
  }

  bool write(Design& d, std::string* error) const override {
    d.arc_sequence.v_mps = v_->exact_value();
    d.arc_sequence.rows.clear();
    for (int r = 0; r < table_->rowCount(); ++r) {
      const std::string row = "Arc sequence, row " + std::to_string(r + 1);
      const auto until = read_cell(table_->item(r, kColUntil), row + ", until t", error);
      if (!until) return false;
      const auto omega = read_cell(table_->item(r, kColArcOmega), row + ", \u03c9", error);
      if (!omega) return false;
      d.arc_sequence.rows.push_back({*until, *omega});
    }
    return true;
  }

  void mark_refused(bool invalid) override { mark_refused_cells(table_, invalid); }

 private:
  void add_row() {
    if (host_.refuse_while_invalid()) return;
    Design d = host_.committed();
    auto& rows = d.arc_sequence.rows;
    const int current = table_->currentRow();
    const std::size_t at = current >= 0 ? static_cast<std::size_t>(current) + 1 : rows.size();
    const double before = at > 0 ? rows[at - 1].until_s : 0.0;
    const double until = at < rows.size() ? 0.5 * (before + rows[at].until_s) : before + 5.0;
    rows.insert(rows.begin() + static_cast<std::ptrdiff_t>(at), core::ArcSequenceRow{until, 0.0});
    host_.edit_to(tr("Add arc-sequence row"), d);
    table_->setCurrentCell(static_cast<int>(at), kColUntil);
  }

  void remove_row() {
    if (host_.refuse_while_invalid()) return;
    Design d = host_.committed();
    auto& rows = d.arc_sequence.rows;
    const int current = table_->currentRow();
    if (rows.empty()) return;
    const std::size_t at = current >= 0 ? static_cast<std::size_t>(current) : rows.size() - 1;
    rows.erase(rows.begin() + static_cast<std::ptrdiff_t>(at));
    host_.edit_to(tr("Remove arc-sequence row"), d);
  }

  PageHost& host_;
  QWidget* page_{nullptr};
  SpinBox* v_{nullptr};
  QTableWidget* table_{nullptr};
};

}  // namespace

std::unique_ptr<PresetPage> make_arc_sequence_page(PageHost& host) {
  return std::make_unique<ArcSequencePage>(host);
}

}  // namespace ts::ui::designer
