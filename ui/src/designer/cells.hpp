#pragma once
// The designer's table cells (private to ts_ui): a cell shows a number as text and keeps the exact
// value behind it, so an unchanged cell reads back exactly; a changed cell is parsed (C locale,
// else the user's locale). Angle cells show degrees and keep the unit of the exact value.
//
// Thread: Qt main thread.

#include <QColor>
#include <QString>

#include <optional>
#include <string>

#include "trackstation/formats/trajectory_file.hpp"

class QTableWidget;
class QTableWidgetItem;

namespace ts::ui::designer {

/// The background of input that was refused (still shown, not taken).
inline const QColor kRefusedInput(253, 226, 224);

/// A number as a cell shows it: exact when short ("0.1", "20"), else 7 significant digits.
QString shown_number(double value);

/// An angle in degrees, whatever unit it was given in.
double deg_of(const formats::AngleValue& a);

/// Sets the cell at (row, column) to `exact`; a computed cell is italic and grey with 5 digits.
void set_number_cell(QTableWidget* table, int row, int column, double exact, bool editable = true,
                     bool computed = false);
void set_angle_cell(QTableWidget* table, int row, int column, const formats::AngleValue& angle);
/// A cell the row's type does not use: empty, grey, not editable.
void set_unused_cell(QTableWidget* table, int row, int column);

/// True when the cell's text differs from what was set.
bool cell_changed(const QTableWidgetItem* item);

/// The number in a cell: its exact value when the text is unchanged, else the text read as a
/// number. Sets *error (naming `where`) when it is not one.
std::optional<double> read_cell(const QTableWidgetItem* item, const std::string& where, std::string* error);
std::optional<formats::AngleValue> read_angle_cell(const QTableWidgetItem* item, const std::string& where,
                                                   std::string* error);

/// Marks the editable cells whose text was changed red while `invalid`, else clears them.
void mark_refused_cells(QTableWidget* table, bool invalid);

}  // namespace ts::ui::designer
