#include "cells.hpp"

#include <QBrush>
#include <QLocale>
#include <QObject>
#include <QSignalBlocker>
#include <QTableWidget>

#include <cmath>

#include "trackstation/core/angles.hpp"
#include "trackstation/formats/json_writer.hpp"

namespace ts::ui::designer {

namespace {

constexpr int kShownRole = Qt::UserRole;      // the text a cell showed when it was set
constexpr int kExactRole = Qt::UserRole + 1;  // the exact value behind that text
constexpr int kUnitRole = Qt::UserRole + 2;   // angle cells: true when the exact value is in degrees

/// The table cell at (row, column), created when missing (so a cell being edited is never deleted).
QTableWidgetItem* cell(QTableWidget* table, int row, int column) {
  QTableWidgetItem* item = table->item(row, column);
  if (item == nullptr) {
    item = new QTableWidgetItem;
    table->setItem(row, column, item);
  }
  return item;
}

}  // namespace

QString shown_number(double value) {
  const std::string exact = formats::format_shortest(value);
  return exact.size() <= 9 ? QString::fromStdString(exact) : QString::number(value, 'g', 7);
}

double deg_of(const formats::AngleValue& a) {
  return a.degrees ? a.value : core::rad_to_deg(a.value);
}

void set_number_cell(QTableWidget* table, int row, int column, double exact, bool editable, bool computed) {
  QTableWidgetItem* item = cell(table, row, column);
  // Computed values are for reading: 5 significant digits (typing one replaces it).
  const QString text = computed ? QString::number(exact, 'g', 5) : shown_number(exact);
  item->setText(text);
  item->setData(kShownRole, text);
  item->setData(kExactRole, exact);
  item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
  item->setFlags(editable ? Qt::ItemIsEnabled | Qt::ItemIsSelectable | Qt::ItemIsEditable
                          : Qt::ItemIsEnabled | Qt::ItemIsSelectable);
  QFont font = item->font();
  font.setItalic(computed);
  item->setFont(font);
  item->setForeground(computed ? QBrush(QColor(120, 120, 120)) : QBrush());
  item->setBackground(QBrush());
  item->setToolTip(computed ? QObject::tr("computed; type a value to give this one instead") : QString());
}

void set_angle_cell(QTableWidget* table, int row, int column, const formats::AngleValue& angle) {
  set_number_cell(table, row, column, deg_of(angle));
  QTableWidgetItem* item = table->item(row, column);
  item->setData(kExactRole, angle.value);
  item->setData(kUnitRole, angle.degrees);
}

void set_unused_cell(QTableWidget* table, int row, int column) {
  QTableWidgetItem* item = cell(table, row, column);
  item->setText(QString());
  item->setData(kShownRole, QString());
  item->setFlags(Qt::ItemIsEnabled | Qt::ItemIsSelectable);
  item->setBackground(QBrush(QColor(242, 242, 242)));
  item->setToolTip(QString());
}

bool cell_changed(const QTableWidgetItem* item) {
  return item != nullptr && item->text().trimmed() != item->data(kShownRole).toString();
}

std::optional<double> read_cell(const QTableWidgetItem* item, const std::string& where, std::string* error) {
  if (item == nullptr) {
    *error = where + ": is empty";
    return std::nullopt;
  }
  if (!cell_changed(item)) return item->data(kExactRole).toDouble();
  const QString text = item->text().trimmed();
  if (text.isEmpty()) {
    *error = where + ": is empty";
    return std::nullopt;
  }
  bool ok = false;
  double value = QLocale::c().toDouble(text, &ok);
  if (!ok) value = QLocale().toDouble(text, &ok);
  if (!ok || !std::isfinite(value)) {
    *error = where + ": '" + text.toStdString() + "' is not a number";
    return std::nullopt;
  }
  return value;
}

std::optional<formats::AngleValue> read_angle_cell(const QTableWidgetItem* item, const std::string& where,
                                                   std::string* error) {
  if (item != nullptr && !cell_changed(item)) {
    return formats::AngleValue{item->data(kExactRole).toDouble(), item->data(kUnitRole).toBool()};
  }
  const std::optional<double> deg = read_cell(item, where, error);
  if (!deg) return std::nullopt;
  return formats::AngleValue::from_deg(*deg);
}

void mark_refused_cells(QTableWidget* table, bool invalid) {
  const QSignalBlocker block(table);
  for (int r = 0; r < table->rowCount(); ++r) {
    for (int c = 0; c < table->columnCount(); ++c) {
      QTableWidgetItem* item = table->item(r, c);
      if (item == nullptr || !(item->flags() & Qt::ItemIsEditable)) continue;
      item->setBackground(invalid && cell_changed(item) ? QBrush(kRefusedInput) : QBrush());
    }
  }
}

}  // namespace ts::ui::designer
