#pragma once
// A preset page of the designer (private to ts_ui): the editors of one preset of `ui::Design`.
// A page reads a design into its editors and writes its editors into a design; what an edit
// becomes (validation, the undo command) is the designer's, reached through `PageHost`.
//
//   designer --read(design)--> page editors --user edit--> host.edit() --> designer reads every
//   page's write(design) into a candidate, validates it, pushes an undo command, reads it back
//
// Thread: Qt main thread.

#include <QString>

#include <memory>
#include <string>

#include "trackstation/ui/designer_model.hpp"

class QComboBox;
class QLabel;
class QObject;
class QWidget;

namespace ts::ui::designer {

class SpinBox;

/// Merge ids of the undo commands (one per editor field; spin-box drags of a field merge).
enum Field : int {
  kFieldNone = -1,
  kFieldTs = 1,
  kFieldStartX,
  kFieldStartY,
  kFieldStartTheta,
  kFieldRobotX,
  kFieldRobotY,
  kFieldRobotTheta,
  kFieldSquareSide,
  kFieldSquareSpeed,
  kFieldSquareRadius,
  kFieldArcV,
  kFieldEightCx,
  kFieldEightCy,
  kFieldEightAx,
  kFieldEightAy,
  kFieldEightFx,
  kFieldEightDuration,
};

/// What a page asks of the designer that holds it.
class PageHost {
 public:
  virtual ~PageHost() = default;
  /// The editors changed: read them all into a candidate design (`field` and `session` merge drags).
  virtual void edit(const QString& what, int field = kFieldNone, int session = 0) = 0;
  /// A button asks for this design (checked and pushed like an edit).
  virtual void edit_to(const QString& what, const Design& candidate) = 0;
  /// True (with a message shown) while an editor holds refused input.
  virtual bool refuse_while_invalid() = 0;
  /// The last valid design.
  virtual const Design& committed() const = 0;
  /// True while the editors are filled from a design (their signals are not edits).
  virtual bool applying() const = 0;
  /// The folder relative paths of the design's file are written against ("" for none).
  virtual std::string json_dir() const = 0;
  /// The QObject the page's connections live on.
  virtual QObject* context() = 0;
};

class PresetPage {
 public:
  virtual ~PresetPage() = default;
  /// The page's widget (owned by whoever adds it to a layout).
  virtual QWidget* widget() = 0;
  /// Shows this page's part of `d` in its editors (the host blocks nothing: the page does).
  virtual void read(const Design& d) = 0;
  /// Writes the editors into `d`; false with *error set when a cell holds no number.
  virtual bool write(Design& d, std::string* error) const = 0;
  /// Marks refused input of the page's tables while `invalid` (spin boxes are the host's).
  virtual void mark_refused(bool /*invalid*/) {}
};

/// Connects an editor to `host.edit(what, ...)` (spin-box steps carry `field` to merge drags).
void watch(PageHost& host, SpinBox* spin, Field field, const QString& what);
void watch(PageHost& host, QComboBox* combo, const QString& what);

/// A note under a form (grey, wrapped).
QLabel* make_note();

/// The designer's translation context (the texts are TrajectoryDesigner's).
QString tr(const char* text);

std::unique_ptr<PresetPage> make_square_page(PageHost& host);
std::unique_ptr<PresetPage> make_arc_sequence_page(PageHost& host);
std::unique_ptr<PresetPage> make_segment_page(PageHost& host);
std::unique_ptr<PresetPage> make_figure_eight_page(PageHost& host);
std::unique_ptr<PresetPage> make_file_page(PageHost& host);

}  // namespace ts::ui::designer
