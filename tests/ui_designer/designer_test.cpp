// The trajectory designer, driven through its widgets with QTest on the offscreen platform.
#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QPushButton>
#include <QSignalSpy>
#include <QSplitter>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <QTreeWidget>
#include <QUndoStack>

#include <cmath>
#include <numbers>

#include <qcustomplot.h>

#include "trackstation/core/feasibility.hpp"
#include "trackstation/formats/trajectory_file.hpp"
#include "trackstation/test_support/plot_checks.hpp"
#include "trackstation/ui/trajectory_designer.hpp"

namespace ts::ui {
namespace {

const std::string kResources = TS_RESOURCES_DIR;
QString resource(const char* name) {
  return QString::fromStdString(kResources + "/trajectories/" + name);
}

template <class T>
T* child(const QWidget& parent, const char* name) {
  T* w = parent.findChild<T*>(QString::fromLatin1(name));
  EXPECT_NE(w, nullptr) << "no child " << name;
  return w;
}

/// Types text into a spin box as a user would: select all, type, Enter.
void type_into(QDoubleSpinBox* spin, const QString& text) {
  spin->selectAll();
  QTest::keyClicks(spin, text);
  QTest::keyClick(spin, Qt::Key_Return);
}

/// Edits a table cell's text as the item delegate would on commit.
void set_cell(QTableWidget* table, int row, int column, const QString& text) {
  QTableWidgetItem* item = table->item(row, column);
  ASSERT_NE(item, nullptr) << row << "," << column;
  item->setText(text);
}

void expect_same_trajectory(const core::Trajectory& a, const core::Trajectory& b, double tolerance) {
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    const auto& p = a.samples[i];
    const auto& r = b.samples[i];
    ASSERT_NEAR(p.t_s, r.t_s, tolerance) << i;
    ASSERT_NEAR(p.x_m, r.x_m, tolerance) << i;
    ASSERT_NEAR(p.y_m, r.y_m, tolerance) << i;
    ASSERT_NEAR(p.theta_rad, r.theta_rad, tolerance) << i;
    ASSERT_NEAR(p.v_mps, r.v_mps, tolerance) << i;
    ASSERT_NEAR(p.omega_radps, r.omega_radps, tolerance) << i;
  }
  ASSERT_EQ(a.robot_initial.has_value(), b.robot_initial.has_value());
  if (a.robot_initial) {
    EXPECT_NEAR(a.robot_initial->x_m, b.robot_initial->x_m, tolerance);
    EXPECT_NEAR(a.robot_initial->y_m, b.robot_initial->y_m, tolerance);
    EXPECT_NEAR(a.robot_initial->theta_rad, b.robot_initial->theta_rad, tolerance);
  }
}

class Designer : public ::testing::Test {
 protected:
  void SetUp() override {
    designer = std::make_unique<TrajectoryDesigner>();
    designer->resize(1400, 860);
    designer->show();
    // No dialog may ever block a test: a prompt that was not expected fails it.
    designer->set_save_prompt([](const QString&) {
      ADD_FAILURE() << "unexpected save prompt";
      return QMessageBox::Cancel;
    });
    designer->set_file_chooser([](TrajectoryDesigner::FileDialog, const QString&) {
      ADD_FAILURE() << "unexpected file dialog";
      return QString();
    });
  }
  QString banner() const { return child<QLabel>(*designer, "designer_message")->text(); }
  bool banner_visible() const { return child<QLabel>(*designer, "designer_message")->isVisible(); }
  void choose_preset(int index) { child<QComboBox>(*designer, "preset")->setCurrentIndex(index); }
  QAction* action(const char* name) { return designer->findChild<QAction*>(QString::fromLatin1(name)); }

  std::unique_ptr<TrajectoryDesigner> designer;
};

// ---- the paper square, built by the widgets ----------------------------------------------------

TEST_F(Designer, BuildsThePaperSquareByItsWidgets) {
  const core::Trajectory paper =
      formats::load_trajectory_file(resource("paper_square.json").toStdString()).trajectory;
  QSignalSpy changed(designer.get(), &TrajectoryDesigner::trajectory_changed);

  choose_preset(1);  // away and back: the preset combo is what selects the square
  EXPECT_EQ(designer->design().kind, DesignKind::kArcSequence);
  choose_preset(0);
  EXPECT_EQ(designer->design().kind, DesignKind::kSquare);
  type_into(child<QDoubleSpinBox>(*designer, "square_side"), "2");
  type_into(child<QDoubleSpinBox>(*designer, "square_speed"), "0.1");
  child<QComboBox>(*designer, "square_corners")->setCurrentIndex(0);
  type_into(child<QDoubleSpinBox>(*designer, "sample_time"), "0.1");
  QTest::mouseClick(child<QCheckBox>(*designer, "robot_enabled"), Qt::LeftButton);
  ASSERT_TRUE(child<QCheckBox>(*designer, "robot_enabled")->isChecked());
  type_into(child<QDoubleSpinBox>(*designer, "robot_x"), "0");
  type_into(child<QDoubleSpinBox>(*designer, "robot_y"), "-0.5");
  type_into(child<QDoubleSpinBox>(*designer, "robot_theta"), "0");
  QLineEdit* name = child<QLineEdit>(*designer, "trajectory_name");
  name->selectAll();
  QTest::keyClicks(name, "Paper square");
  QTest::keyClick(name, Qt::Key_Return);

  ASSERT_TRUE(designer->is_valid()) << designer->validation_message().toStdString();
  EXPECT_GE(changed.count(), 5);
  const core::Trajectory built = designer->trajectory();
  expect_same_trajectory(built, paper, 1e-9);
  EXPECT_EQ(built.samples.size(), 801u);
  EXPECT_EQ(designer->trajectory_name(), QStringLiteral("Paper square"));
  EXPECT_TRUE(designer->is_modified());
  // The heading jumps are listed (information, not violations) and the paper robot can drive it.
  EXPECT_TRUE(designer->feasibility().feasible());
  EXPECT_EQ(designer->feasibility().heading_jumps.size(), 3u);
}

TEST_F(Designer, SquareWithArcCornersIsARoundedSquare) {
  choose_preset(0);
  type_into(child<QDoubleSpinBox>(*designer, "square_side"), "2");
  child<QComboBox>(*designer, "square_corners")->setCurrentIndex(1);
  type_into(child<QDoubleSpinBox>(*designer, "square_radius"), "0.5");
  ASSERT_TRUE(designer->is_valid()) << designer->validation_message().toStdString();
  const core::Trajectory t = designer->trajectory();
  ASSERT_FALSE(t.samples.empty());
  // Ends where it started (within the last sample's step) heading -y after three quarter turns,
  // and never jumps in heading.
  EXPECT_NEAR(t.samples.back().x_m, 0.0, 1e-9);
  EXPECT_NEAR(t.samples.back().y_m, 0.0, 0.1 * 0.1);
  EXPECT_NEAR(t.samples.back().theta_rad, 1.5 * std::numbers::pi, 1e-9);
  EXPECT_NEAR(t.samples[100].x_m, 1.0, 1e-12);  // 10 s along the first side (2 m - 0.5 m long)
  EXPECT_NEAR(t.samples[100].y_m, 0.0, 1e-12);
  EXPECT_TRUE(designer->feasibility().heading_jumps.empty());
  double max_omega = 0;
  for (const auto& s : t.samples) max_omega = std::max(max_omega, std::abs(s.omega_radps));
  EXPECT_NEAR(max_omega, 0.1 / 0.5, 1e-12);
  // Clockwise mirrors it.
  child<QComboBox>(*designer, "square_direction")->setCurrentIndex(1);
  EXPECT_NEAR(designer->trajectory().samples.back().theta_rad, -1.5 * std::numbers::pi, 1e-9);
  EXPECT_NEAR(designer->trajectory().samples.back().y_m, 0.0, 0.1 * 0.1);
}

// ---- arc sequence ------------------------------------------------------------------------------

TEST_F(Designer, ArcSequenceTableEdits) {
  QString error;
  ASSERT_TRUE(designer->open_file(resource("paper_arcs.json"), &error)) << error.toStdString();
  EXPECT_EQ(designer->design().kind, DesignKind::kArcSequence);
  EXPECT_EQ(child<QComboBox>(*designer, "preset")->currentIndex(), 1);
  const core::Trajectory paper =
      formats::load_trajectory_file(resource("paper_arcs.json").toStdString()).trajectory;
  expect_same_trajectory(designer->trajectory(), paper, 0.0);  // exactly the file's

  auto* table = child<QTableWidget>(*designer, "arc_table");
  ASSERT_EQ(table->rowCount(), 4);
  EXPECT_EQ(table->item(1, 0)->text(), QStringLiteral("27"));
  EXPECT_EQ(table->item(1, 1)->text(), QStringLiteral("0.3"));

  set_cell(table, 1, 0, "30");  // row 2 until 30 s
  set_cell(table, 2, 1, "-0.2");
  ASSERT_TRUE(designer->is_valid()) << designer->validation_message().toStdString();
  const auto& rows = designer->design().arc_sequence.rows;
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[1].until_s, 30.0);
  EXPECT_EQ(rows[2].omega_radps, -0.2);
  EXPECT_EQ(table->item(2, 2)->text(), QStringLiteral("6"));  // row 3 now lasts 36 - 30 s
  // The trajectory is the core's arc sequence with these rows.
  const core::ArcSequence expected{{0, 0, -0.2}, 0.2, {{15, 0.025}, {30, 0.30}, {36, -0.2}, {47.2, 0.287}}};
  core::Trajectory core_t = core::sample_segments(core::to_segment_path(expected), 0.1);
  core_t.robot_initial = core::Pose{0, -0.5, 0};
  expect_same_trajectory(designer->trajectory(), core_t, 1e-12);

  // Add a row after the selected one (between rows 1 and 2: halfway in time), then at the end.
  table->setCurrentCell(0, 0);
  QTest::mouseClick(child<QPushButton>(*designer, "arc_add"), Qt::LeftButton);
  ASSERT_EQ(designer->design().arc_sequence.rows.size(), 5u);
  EXPECT_EQ(designer->design().arc_sequence.rows[1].until_s, 22.5);
  EXPECT_EQ(designer->design().arc_sequence.rows[1].omega_radps, 0.0);
  table->setCurrentCell(4, 0);
  QTest::mouseClick(child<QPushButton>(*designer, "arc_add"), Qt::LeftButton);
  ASSERT_EQ(designer->design().arc_sequence.rows.size(), 6u);
  EXPECT_EQ(designer->design().arc_sequence.rows[5].until_s, 52.2);
  EXPECT_NEAR(designer->trajectory().duration_s(), 52.2, 1e-9);

  // Remove the selected row.
  table->setCurrentCell(1, 0);
  QTest::mouseClick(child<QPushButton>(*designer, "arc_remove"), Qt::LeftButton);
  ASSERT_EQ(designer->design().arc_sequence.rows.size(), 5u);
  EXPECT_EQ(designer->design().arc_sequence.rows[1].until_s, 30.0);

  // The speed spin box.
  type_into(child<QDoubleSpinBox>(*designer, "arc_v"), "0.15");
  EXPECT_EQ(designer->design().arc_sequence.v_mps, 0.15);
  EXPECT_NEAR(designer->trajectory().samples[10].v_mps, 0.15, 1e-12);
}

// ---- segment list ------------------------------------------------------------------------------

TEST_F(Designer, SegmentListEdits) {
  choose_preset(2);
  auto* table = child<QTableWidget>(*designer, "segment_table");
  const std::size_t n0 = designer->design().segments.segments.size();
  ASSERT_EQ(table->rowCount(), static_cast<int>(n0));
  ASSERT_GE(n0, 3u);

  // Add a turn after row 1.
  table->setCurrentCell(0, 1);
  action("segment_add_2")->trigger();
  auto segments = designer->design().segments.segments;
  ASSERT_EQ(segments.size(), n0 + 1);
  ASSERT_TRUE(std::holds_alternative<formats::TurnSpec>(segments[1]));
  EXPECT_EQ(std::get<formats::TurnSpec>(segments[1]).angle, formats::AngleValue::from_deg(90));

  // Edit its angle and rate.
  set_cell(table, 1, 5, "-45");
  set_cell(table, 1, 6, "0.25");
  segments = designer->design().segments.segments;
  EXPECT_EQ(std::get<formats::TurnSpec>(segments[1]).angle, formats::AngleValue::from_deg(-45));
  EXPECT_EQ(std::get<formats::TurnSpec>(segments[1]).rate_radps, 0.25);
  EXPECT_EQ(table->item(1, 3)->text(), QString::number(std::numbers::pi / 4 / 0.25, 'g', 5));  // computed

  // Change the first straight's type to an arc: speed and duration are kept.
  const formats::StraightSpec first = std::get<formats::StraightSpec>(segments[0]);
  auto* type = qobject_cast<QComboBox*>(table->cellWidget(0, 0));
  ASSERT_NE(type, nullptr);
  type->setCurrentIndex(1);
  segments = designer->design().segments.segments;
  ASSERT_TRUE(std::holds_alternative<formats::ArcSpec>(segments[0]));
  EXPECT_EQ(std::get<formats::ArcSpec>(segments[0]).v_mps, first.v_mps);
  EXPECT_EQ(std::get<formats::ArcSpec>(segments[0]).duration_s, first.duration());
  set_cell(table, 0, 2, "0.05");
  EXPECT_EQ(std::get<formats::ArcSpec>(designer->design().segments.segments[0]).omega_radps, 0.05);

  // A straight by distance: typing a duration switches it to "by duration".
  const int straight_row = 3;  // the default list's second straight (0.5 m), after the inserted turn
  ASSERT_TRUE(std::holds_alternative<formats::StraightSpec>(designer->design().segments.segments[3]));
  set_cell(table, straight_row, 4, "2");  // distance
  auto s = std::get<formats::StraightSpec>(designer->design().segments.segments[3]);
  EXPECT_TRUE(s.by_distance);
  EXPECT_EQ(s.distance_m, 2.0);
  EXPECT_EQ(table->item(straight_row, 3)->text(), QStringLiteral("20"));  // 2 m at 0.1 m/s
  set_cell(table, straight_row, 3, "12");
  s = std::get<formats::StraightSpec>(designer->design().segments.segments[3]);
  EXPECT_FALSE(s.by_distance);
  EXPECT_EQ(s.duration_s, 12.0);

  // Move the turn down, then up again; remove it.
  const auto before_move = designer->design().segments.segments;
  table->setCurrentCell(1, 1);
  QTest::mouseClick(child<QPushButton>(*designer, "segment_down"), Qt::LeftButton);
  segments = designer->design().segments.segments;
  EXPECT_TRUE(std::holds_alternative<formats::TurnSpec>(segments[2]));
  EXPECT_EQ(table->currentRow(), 2);
  QTest::mouseClick(child<QPushButton>(*designer, "segment_up"), Qt::LeftButton);
  EXPECT_TRUE(designer->design().segments.segments == before_move);
  table->setCurrentCell(1, 1);
  QTest::mouseClick(child<QPushButton>(*designer, "segment_remove"), Qt::LeftButton);
  EXPECT_EQ(designer->design().segments.segments.size(), n0);

  // The trajectory is the core's sampling of these segments.
  core::SegmentPath path;
  for (const auto& spec : designer->design().segments.segments)
    path.segments.push_back(formats::to_core_segment(spec));
  const core::Trajectory expected = core::sample_segments(path, 0.1);
  expect_same_trajectory(designer->trajectory(), expected, 1e-12);
}

TEST_F(Designer, SquareAndArcsConvertToSegments) {
  choose_preset(0);
  QTest::mouseClick(child<QPushButton>(*designer, "square_as_segments"), Qt::LeftButton);
  EXPECT_EQ(designer->design().kind, DesignKind::kSegments);
  EXPECT_EQ(child<QTableWidget>(*designer, "segment_table")->rowCount(), 7);
  designer->undo_stack()->undo();
  EXPECT_EQ(designer->design().kind, DesignKind::kSquare);
}

// ---- undo / redo -------------------------------------------------------------------------------

TEST_F(Designer, UndoRedoRestoresExactly) {
  QUndoStack* stack = designer->undo_stack();
  std::vector<Design> designs{designer->design()};
  std::vector<std::string> json{designer->trajectory_json()};
  const auto record = [&] {
    designs.push_back(designer->design());
    json.push_back(designer->trajectory_json());
  };
  type_into(child<QDoubleSpinBox>(*designer, "square_side"), "1.5");
  record();
  choose_preset(3);
  record();
  type_into(child<QDoubleSpinBox>(*designer, "eight_ax"), "1.25");
  record();
  choose_preset(1);
  record();
  set_cell(child<QTableWidget>(*designer, "arc_table"), 0, 1, "0.125");
  record();
  QTest::mouseClick(child<QCheckBox>(*designer, "robot_enabled"), Qt::LeftButton);
  record();
  ASSERT_EQ(stack->count(), 6);
  for (std::size_t i = 1; i < designs.size(); ++i) EXPECT_FALSE(designs[i] == designs[i - 1]) << i;

  for (int i = static_cast<int>(designs.size()) - 2; i >= 0; --i) {
    stack->undo();
    EXPECT_TRUE(designer->design() == designs[static_cast<std::size_t>(i)]) << i;
    EXPECT_EQ(designer->trajectory_json(), json[static_cast<std::size_t>(i)]) << i;
  }
  EXPECT_FALSE(designer->is_modified());
  EXPECT_EQ(child<QComboBox>(*designer, "preset")->currentIndex(), 0);
  EXPECT_EQ(child<QDoubleSpinBox>(*designer, "square_side")->value(), 1.0);
  for (std::size_t i = 1; i < designs.size(); ++i) {
    stack->redo();
    EXPECT_TRUE(designer->design() == designs[i]) << i;
    EXPECT_EQ(designer->trajectory_json(), json[i]) << i;
  }
  EXPECT_EQ(child<QTableWidget>(*designer, "arc_table")->item(0, 1)->text(), QStringLiteral("0.125"));
  // The edit actions are the stack's.
  QAction* undo = action("designer_undo");
  ASSERT_NE(undo, nullptr);
  undo->trigger();
  EXPECT_TRUE(designer->design() == designs[designs.size() - 2]);
}

TEST_F(Designer, SpinBoxDragsMergeIntoOneCommand) {
  QUndoStack* stack = designer->undo_stack();
  auto* side = child<QDoubleSpinBox>(*designer, "square_side");
  const double start = designer->design().square.side_m;
  for (int i = 0; i < 5; ++i) side->stepBy(1);  // arrow clicks, keys or wheel: one drag
  EXPECT_EQ(stack->count(), 1);
  EXPECT_NEAR(designer->design().square.side_m, start + 0.5, 1e-12);
  Q_EMIT side->editingFinished();  // the drag ends (focus out or Enter)
  side->stepBy(1);
  EXPECT_EQ(stack->count(), 2);
  stack->undo();
  EXPECT_NEAR(designer->design().square.side_m, start + 0.5, 1e-12);
  stack->undo();
  EXPECT_EQ(designer->design().square.side_m, start);
  // A drag that returns to where it began leaves no command.
  Q_EMIT side->editingFinished();
  side->stepBy(1);
  side->stepBy(-1);
  EXPECT_EQ(stack->index(), 0);
}

// ---- files -------------------------------------------------------------------------------------

TEST_F(Designer, SaveOpenRoundTrip) {
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  QSignalSpy modified(designer.get(), &TrajectoryDesigner::modified_changed);
  QSignalSpy path_changed(designer.get(), &TrajectoryDesigner::file_path_changed);
  choose_preset(3);
  type_into(child<QDoubleSpinBox>(*designer, "eight_ay"), "0.75");
  QTest::mouseClick(child<QCheckBox>(*designer, "robot_enabled"), Qt::LeftButton);
  type_into(child<QDoubleSpinBox>(*designer, "robot_theta"), "45");
  ASSERT_TRUE(designer->is_modified());
  ASSERT_GE(modified.count(), 1);
  EXPECT_TRUE(modified.last().at(0).toBool());

  const QString path = dir.filePath("eight.json");
  QString error;
  ASSERT_TRUE(designer->save_file(path, &error)) << error.toStdString();
  EXPECT_FALSE(designer->is_modified());
  EXPECT_FALSE(modified.last().at(0).toBool());
  EXPECT_EQ(designer->file_path(), path);
  ASSERT_EQ(path_changed.count(), 1);
  // The file is a normal trajectory file.
  const formats::TrajectoryFile loaded = formats::load_trajectory_file(path.toStdString());
  expect_same_trajectory(loaded.trajectory, designer->trajectory(), 0.0);

  TrajectoryDesigner other;
  ASSERT_TRUE(other.open_file(path, &error)) << error.toStdString();
  EXPECT_TRUE(other.design() == designer->design());
  expect_same_trajectory(other.trajectory(), designer->trajectory(), 0.0);
  EXPECT_EQ(other.trajectory_json(), designer->trajectory_json());
  EXPECT_FALSE(other.is_modified());
  EXPECT_EQ(child<QComboBox>(other, "preset")->currentIndex(), 3);

  // Every resource opens, shows in the editor that fits, and saves back to the same trajectory.
  for (const char* name :
       {"paper_square.json", "paper_arcs.json", "figure_eight.json", "reverse_parking.json",
        "circle_reverse.json", "sine_wave_expression.json", "table_ellipse.json"}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(other.open_file(resource(name), &error)) << error.toStdString();
    const core::Trajectory original = formats::load_trajectory_file(resource(name).toStdString()).trajectory;
    expect_same_trajectory(other.trajectory(), original, 1e-12);
    const QString copy = dir.filePath(QStringLiteral("copy_%1").arg(QString::fromLatin1(name)));
    ASSERT_TRUE(other.save_file(copy, &error)) << error.toStdString();
    expect_same_trajectory(formats::load_trajectory_file(copy.toStdString()).trajectory, original, 1e-12);
  }
  ASSERT_TRUE(other.open_file(resource("paper_square.json"), &error));
  EXPECT_EQ(other.design().kind, DesignKind::kSquare);  // recognised as the square preset
  EXPECT_EQ(other.design().square.side_m, 2.0);
  ASSERT_TRUE(other.open_file(resource("reverse_parking.json"), &error));
  EXPECT_EQ(other.design().kind, DesignKind::kSegments);
  ASSERT_TRUE(other.open_file(resource("sine_wave_expression.json"), &error));
  EXPECT_EQ(other.design().kind, DesignKind::kFile);
  EXPECT_TRUE(child<QLabel>(other, "file_note")->text().contains(QStringLiteral("0.3 * sin(0.2 * t)")));
}

TEST_F(Designer, ImportsTheSampledCsvForm) {
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  QString error;
  const QString csv = resource("table_ellipse.csv");
  ASSERT_TRUE(designer->open_file(csv, &error)) << error.toStdString();
  EXPECT_EQ(designer->design().kind, DesignKind::kFile);
  EXPECT_TRUE(designer->is_modified());  // imported, not saved
  EXPECT_TRUE(designer->file_path().isEmpty());
  const core::Trajectory expected = formats::trajectory_from_table_csv(csv.toStdString(), 0.1);
  expect_same_trajectory(designer->trajectory(), expected, 0.0);

  // Saved next to nothing: the JSON refers to the CSV by a relative path and reopens the same.
  const QString path = dir.filePath("sub/ellipse.json");
  ASSERT_TRUE(QDir().mkpath(dir.filePath("sub")));
  ASSERT_TRUE(designer->save_file(path, &error)) << error.toStdString();
  EXPECT_TRUE(QString::fromStdString(designer->trajectory_json()).contains(QStringLiteral("\"file\": \"../")))
      << designer->trajectory_json();
  TrajectoryDesigner other;
  ASSERT_TRUE(other.open_file(path, &error)) << error.toStdString();
  expect_same_trajectory(other.trajectory(), expected, 0.0);

  // The Import action reads the chosen file as a table whatever its suffix.
  const QString txt = dir.filePath("ellipse.txt");
  ASSERT_TRUE(QFile::copy(csv, txt));
  other.set_file_chooser([&](TrajectoryDesigner::FileDialog kind, const QString&) {
    EXPECT_EQ(kind, TrajectoryDesigner::FileDialog::kImportCsv);
    return txt;
  });
  other.findChild<QAction*>(QStringLiteral("designer_import"))->trigger();
  EXPECT_TRUE(other.is_modified());
  EXPECT_EQ(other.trajectory_name(), QStringLiteral("ellipse"));
  expect_same_trajectory(other.trajectory(), expected, 0.0);
  other.set_save_prompt([](const QString&) { return QMessageBox::Discard; });

  // A broken CSV is refused with its line, and the design stays.
  const QString bad = dir.filePath("bad.csv");
  QFile f(bad);
  ASSERT_TRUE(f.open(QIODevice::WriteOnly));
  f.write("t,x,y\n0,0,0\n1,abc,0\n2,2,0\n");
  f.close();
  const Design before = other.design();
  EXPECT_FALSE(other.open_file(bad, &error));
  EXPECT_TRUE(error.contains(QStringLiteral("line 3"))) << error.toStdString();
  EXPECT_TRUE(other.design() == before);
}

TEST_F(Designer, ActionsOpenAndSaveThroughTheChooser) {
  QTemporaryDir dir;
  const QString path = dir.filePath("saved.json");
  TrajectoryDesigner::FileDialog asked{};
  designer->set_file_chooser([&](TrajectoryDesigner::FileDialog kind, const QString&) {
    asked = kind;
    return kind == TrajectoryDesigner::FileDialog::kSaveAs ? dir.filePath("saved")
                                                           : resource("paper_arcs.json");
  });
  QList<QAction*> files = designer->file_actions();
  ASSERT_EQ(files.size(), 5);
  for (QAction* a : files) EXPECT_FALSE(a->shortcut().isEmpty()) << a->text().toStdString();
  ASSERT_EQ(designer->edit_actions().size(), 2);
  action("designer_open")->trigger();  // not modified: no prompt
  EXPECT_EQ(asked, TrajectoryDesigner::FileDialog::kOpen);
  EXPECT_EQ(designer->design().kind, DesignKind::kArcSequence);
  type_into(child<QDoubleSpinBox>(*designer, "arc_v"), "0.25");
  action("designer_save_as")->trigger();
  EXPECT_EQ(asked, TrajectoryDesigner::FileDialog::kSaveAs);
  EXPECT_EQ(designer->file_path(), path);  // ".json" added
  EXPECT_FALSE(designer->is_modified());
  EXPECT_EQ(formats::load_trajectory_document(path.toStdString()).path.index(), 1u);
}

// ---- invalid input -----------------------------------------------------------------------------

/// After a refused edit: invalid, a visible message containing `text`, the design unchanged.
#define EXPECT_REFUSED(text)                                                                  \
  do {                                                                                        \
    EXPECT_FALSE(designer->is_valid());                                                       \
    EXPECT_TRUE(designer->validation_message().contains(QStringLiteral(text)))                \
        << designer->validation_message().toStdString();                                      \
    EXPECT_TRUE(banner_visible());                                                            \
    EXPECT_TRUE(banner().contains(designer->validation_message())) << banner().toStdString(); \
    EXPECT_TRUE(designer->design() == before);                                                \
    EXPECT_EQ(designer->undo_stack()->count(), commands);                                     \
  } while (0)

TEST_F(Designer, InvalidInputInEveryEditorIsRefusedWithAMessage) {
  const auto fix = [&](QDoubleSpinBox* spin, const char* text) {
    type_into(spin, text);
    EXPECT_TRUE(designer->is_valid()) << designer->validation_message().toStdString();
    EXPECT_FALSE(banner_visible());
  };
  Design before = designer->design();
  int commands = designer->undo_stack()->count();
  const std::string json_before = designer->trajectory_json();

  // General.
  type_into(child<QDoubleSpinBox>(*designer, "sample_time"), "0");
  EXPECT_REFUSED("Sample time Ts must be > 0 s (got 0)");
  EXPECT_EQ(designer->trajectory_json(), json_before);  // the previous valid design stays
  QString error;
  EXPECT_FALSE(designer->save_file(QDir::temp().filePath("never.json"), &error));  // nor saved
  EXPECT_TRUE(error.contains(QStringLiteral("invalid input"))) << error.toStdString();
  fix(child<QDoubleSpinBox>(*designer, "sample_time"), "0.1");

  // Square. The refused input stays in its editor, marked.
  auto* side = child<QDoubleSpinBox>(*designer, "square_side");
  const QColor normal = side->palette().color(QPalette::Base);
  type_into(side, "0");
  EXPECT_REFUSED("Square: side must be > 0 m (got 0)");
  EXPECT_EQ(side->value(), 0.0);
  EXPECT_NE(side->palette().color(QPalette::Base), normal);
  fix(side, "1");
  EXPECT_EQ(side->palette().color(QPalette::Base), normal);
  type_into(child<QDoubleSpinBox>(*designer, "square_speed"), "-0.1");
  EXPECT_REFUSED("Square: speed must be > 0 m/s");
  fix(child<QDoubleSpinBox>(*designer, "square_speed"), "0.1");
  child<QComboBox>(*designer, "square_corners")->setCurrentIndex(1);
  before = designer->design();
  commands = designer->undo_stack()->count();
  type_into(child<QDoubleSpinBox>(*designer, "square_radius"), "0.6");
  EXPECT_REFUSED("corner radius must be at most half the side (0.5 m), got 0.6 m");
  fix(child<QDoubleSpinBox>(*designer, "square_radius"), "0.25");

  // Arc sequence.
  choose_preset(1);
  before = designer->design();
  commands = designer->undo_stack()->count();
  auto* arcs = child<QTableWidget>(*designer, "arc_table");
  set_cell(arcs, 1, 0, "abc");
  EXPECT_REFUSED("Arc sequence, row 2, until t: 'abc' is not a number");
  EXPECT_EQ(arcs->item(1, 0)->text(), QStringLiteral("abc"));
  EXPECT_NE(arcs->item(1, 0)->background(), QBrush());
  EXPECT_EQ(arcs->item(0, 0)->background(), QBrush());
  set_cell(arcs, 1, 0, "10");
  EXPECT_REFUSED("Arc sequence, row 2: until t must be greater than row 1's (15 s), got 10 s");
  set_cell(arcs, 1, 0, "");
  EXPECT_REFUSED("row 2, until t: is empty");
  set_cell(arcs, 1, 0, "27");
  EXPECT_TRUE(designer->is_valid());
  // Removing every row is refused at the last one.
  for (int i = 0; i < 4; ++i) {
    arcs->setCurrentCell(0, 0);
    QTest::mouseClick(child<QPushButton>(*designer, "arc_remove"), Qt::LeftButton);
  }
  EXPECT_EQ(designer->design().arc_sequence.rows.size(), 1u);
  EXPECT_FALSE(designer->is_valid());
  EXPECT_TRUE(designer->validation_message().contains(QStringLiteral("at least one row")));
  set_cell(arcs, 0, 1, "0.1");  // a valid edit clears it
  EXPECT_TRUE(designer->is_valid());
  set_cell(arcs, 0, 0, "20000");
  EXPECT_TRUE(designer->is_valid());
  type_into(child<QDoubleSpinBox>(*designer, "sample_time"), "0.001");
  EXPECT_FALSE(designer->is_valid());
  EXPECT_TRUE(designer->validation_message().contains(QStringLiteral("samples")))
      << designer->validation_message().toStdString();
  fix(child<QDoubleSpinBox>(*designer, "sample_time"), "0.1");
  EXPECT_EQ(designer->design().sample_time_s, 0.1);

  // Segments.
  choose_preset(2);
  before = designer->design();
  commands = designer->undo_stack()->count();
  auto* segments = child<QTableWidget>(*designer, "segment_table");
  set_cell(segments, 1, 3, "0");  // the arc's duration
  EXPECT_REFUSED("Segments, row 2 (arc): duration must be > 0 s (got 0)");
  set_cell(segments, 1, 3, "7.85");
  EXPECT_TRUE(designer->is_valid()) << designer->validation_message().toStdString();
  before = designer->design();
  commands = designer->undo_stack()->count();
  set_cell(segments, 3, 6, "-1");  // the turn's rate
  EXPECT_REFUSED("Segments, row 4 (turn in place): rate must be > 0 rad/s (got -1)");
  set_cell(segments, 3, 6, "0.5");
  set_cell(segments, 3, 5, "0");
  EXPECT_REFUSED("row 4 (turn in place): angle must not be 0");
  set_cell(segments, 3, 5, "1e999");
  EXPECT_REFUSED("'1e999' is not a number");
  set_cell(segments, 3, 5, "-90");
  EXPECT_TRUE(designer->is_valid()) << designer->validation_message().toStdString();
  // Row operations wait until the input is valid.
  set_cell(segments, 0, 1, "x");
  const int rows = segments->rowCount();
  action("segment_add_0")->trigger();
  EXPECT_EQ(segments->rowCount(), rows);
  EXPECT_TRUE(banner().contains(QStringLiteral("Fix the invalid input first"))) << banner().toStdString();
  designer->undo_stack()->undo();  // undo also restores the editors
  EXPECT_TRUE(designer->is_valid());

  // Figure eight.
  choose_preset(3);
  before = designer->design();
  commands = designer->undo_stack()->count();
  type_into(child<QDoubleSpinBox>(*designer, "eight_ax"), "0");
  EXPECT_REFUSED("Figure eight: width ax must be > 0 m (got 0)");
  fix(child<QDoubleSpinBox>(*designer, "eight_ax"), "1");
  type_into(child<QDoubleSpinBox>(*designer, "eight_fx"), "0");
  EXPECT_REFUSED("Figure eight: fx must not be 0");
  fix(child<QDoubleSpinBox>(*designer, "eight_fx"), "0.1");
  type_into(child<QDoubleSpinBox>(*designer, "eight_duration"), "-5");
  EXPECT_REFUSED("Figure eight: duration must be > 0 s (got -5)");
  fix(child<QDoubleSpinBox>(*designer, "eight_duration"), "60");

  // Files: a broken file is refused naming the JSON path, the design stays.
  QTemporaryDir dir;
  QFile f(dir.filePath("broken.json"));
  ASSERT_TRUE(f.open(QIODevice::WriteOnly));
  f.write(R"({"format": "trackstation.trajectory", "version": 1,
             "path": {"type": "segments", "segments": [{"type": "arc", "v_mps": 0.1, "omega_radps": 1, "duration_s": 0}]}})");
  f.close();
  before = designer->design();
  EXPECT_FALSE(designer->open_file(dir.filePath("broken.json"), &error));
  EXPECT_TRUE(error.contains(QStringLiteral("$.path.segments[0].duration_s: must be > 0")))
      << error.toStdString();
  EXPECT_TRUE(designer->design() == before);
  EXPECT_FALSE(designer->open_file(dir.filePath("missing.json"), &error));
  EXPECT_TRUE(error.contains(QStringLiteral("cannot open"))) << error.toStdString();
}

// ---- feasibility -------------------------------------------------------------------------------

TEST_F(Designer, TooFastSquareListsAndHighlightsViolations) {
  choose_preset(0);
  EXPECT_TRUE(designer->feasibility().feasible());
  child<QComboBox>(*designer, "square_corners")->setCurrentIndex(1);  // arcs: the wheels differ in corners
  type_into(child<QDoubleSpinBox>(*designer, "square_side"), "4");
  type_into(child<QDoubleSpinBox>(*designer, "square_radius"), "0.3");
  type_into(child<QDoubleSpinBox>(*designer, "square_speed"), "0.5");
  ASSERT_TRUE(designer->is_valid()) << designer->validation_message().toStdString();
  const core::FeasibilityReport& report = designer->feasibility();
  ASSERT_FALSE(report.feasible());
  // omega = 0.5 / 0.3: the outer wheel runs at 0.5 + omega * 0.2 = 0.833 m/s > 0.6 m/s, three times.
  int right_speed = 0;
  for (const core::Violation& v : report.violations)
    right_speed += v.kind == core::LimitKind::kRightWheelSpeed;
  EXPECT_EQ(right_speed, 3);

  auto* list = child<QTreeWidget>(*designer, "designer_violations");
  int listed = 0;
  for (int i = 0; i < list->topLevelItemCount(); ++i) {
    listed += list->topLevelItem(i)->text(0).contains(QStringLiteral("right wheel speed"));
  }
  EXPECT_EQ(listed, 3);
  EXPECT_TRUE(child<QLabel>(*designer, "designer_summary")->text().contains(QStringLiteral("violation")));
  // Highlighted on the path (red curves named "violation") and on the timeline (bands).
  auto* path = child<QCustomPlot>(*designer, "designer_path_plot");
  int highlighted = 0;
  for (int i = 0; i < path->plottableCount(); ++i) highlighted += path->plottable(i)->name() == "violation";
  EXPECT_EQ(highlighted, static_cast<int>(report.violations.size()));
  auto* timeline = child<QCustomPlot>(*designer, "designer_timeline_plot");
  int bands = 0;
  for (int i = 0; i < timeline->itemCount(); ++i)
    bands += qobject_cast<QCPItemRect*>(timeline->item(i)) != nullptr;
  EXPECT_EQ(bands, static_cast<int>(report.violations.size()) * timeline->axisRectCount());

  // Choosing a violation zooms the (linked) time axes to it and rings it on the path; a double
  // click shows everything again.
  const QCPRange full = timeline->axisRect(0)->axis(QCPAxis::atBottom)->range();
  list->setCurrentItem(list->topLevelItem(0));
  const core::Violation& first = report.violations.front();
  const QCPRange zoomed = timeline->axisRect(0)->axis(QCPAxis::atBottom)->range();
  EXPECT_LE(zoomed.lower, first.t_start_s);
  EXPECT_GE(zoomed.upper, first.t_end_s);
  EXPECT_LT(zoomed.size(), 0.5 * full.size());
  EXPECT_EQ(timeline->axisRect(2)->axis(QCPAxis::atBottom)->range(), zoomed);
  int rings = 0;
  for (int i = 0; i < path->plottableCount(); ++i) rings += path->plottable(i)->name() == "focus";
  EXPECT_EQ(rings, 1);
  QTest::mouseDClick(timeline, Qt::LeftButton, Qt::NoModifier,
                     QPoint(timeline->width() / 2, timeline->height() / 2));
  EXPECT_EQ(timeline->axisRect(0)->axis(QCPAxis::atBottom)->range(), full);

  // A faster robot: no violations any more.
  core::RobotProfile fast;
  fast.limits.max_wheel_speed_mps = 2.0;
  fast.limits.max_wheel_accel_mps2 = 100.0;
  designer->set_robot_profile(fast);
  EXPECT_TRUE(designer->feasibility().feasible());
  EXPECT_TRUE(list->topLevelItem(0)->text(0).contains(QStringLiteral("no violations")));
}

// ---- unsaved changes ---------------------------------------------------------------------------

TEST_F(Designer, MaybeSaveAsksWhenModified) {
  EXPECT_TRUE(designer->maybe_save());  // nothing to save: no prompt
  type_into(child<QDoubleSpinBox>(*designer, "square_side"), "3");
  ASSERT_TRUE(designer->is_modified());

  int asked = 0;
  QMessageBox::StandardButton answer = QMessageBox::Cancel;
  designer->set_save_prompt([&](const QString& name) {
    ++asked;
    EXPECT_EQ(name, designer->trajectory_name());
    return answer;
  });
  EXPECT_FALSE(designer->maybe_save());
  EXPECT_TRUE(designer->is_modified());
  // New asks too, and Cancel keeps the design.
  action("designer_new")->trigger();
  EXPECT_EQ(asked, 2);
  EXPECT_EQ(designer->design().square.side_m, 3.0);

  answer = QMessageBox::Discard;
  EXPECT_TRUE(designer->maybe_save());
  EXPECT_TRUE(designer->is_modified());  // discarding is the caller's business

  QTemporaryDir dir;
  answer = QMessageBox::Save;
  bool chooser_cancels = true;
  designer->set_file_chooser([&](TrajectoryDesigner::FileDialog, const QString& suggested) {
    EXPECT_TRUE(suggested.endsWith(QStringLiteral(".json"))) << suggested.toStdString();
    return chooser_cancels ? QString() : dir.filePath("kept.json");
  });
  EXPECT_FALSE(designer->maybe_save());  // Save, then Cancel in the file dialog: do not go on
  EXPECT_TRUE(designer->is_modified());
  chooser_cancels = false;
  EXPECT_TRUE(designer->maybe_save());
  EXPECT_FALSE(designer->is_modified());
  EXPECT_EQ(formats::load_trajectory_document(dir.filePath("kept.json").toStdString()).path.index(), 0u);

  // Open while modified, answered Discard: the file replaces the design.
  type_into(child<QDoubleSpinBox>(*designer, "square_side"), "4");
  answer = QMessageBox::Discard;
  designer->set_file_chooser(
      [&](TrajectoryDesigner::FileDialog, const QString&) { return resource("figure_eight.json"); });
  action("designer_open")->trigger();
  EXPECT_EQ(designer->design().kind, DesignKind::kFigureEight);
  EXPECT_FALSE(designer->is_modified());
}

TEST_F(Designer, DefaultPromptIsARealMessageBox) {
  designer->set_save_prompt(nullptr);  // the built-in QMessageBox
  type_into(child<QDoubleSpinBox>(*designer, "square_side"), "3");
  QString seen;
  QTimer::singleShot(0, [&] {
    auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
    ASSERT_NE(box, nullptr);
    seen = box->text();
    box->button(QMessageBox::Cancel)->click();
  });
  EXPECT_FALSE(designer->maybe_save());
  EXPECT_TRUE(seen.contains(QStringLiteral("unsaved changes"))) << seen.toStdString();
}

// ---- looks -------------------------------------------------------------------------------------

TEST_F(Designer, PreviewPlotsFollowTheShapeOfTheirRoomAndStayLegible) {
  QString error;
  ASSERT_TRUE(designer->open_file(resource("paper_square.json"), &error)) << error.toStdString();
  auto* split = child<QSplitter>(*designer, "designer_splitter");
  auto* plots = child<QSplitter>(*designer, "designer_plots");
  auto* path = child<QCustomPlot>(*designer, "designer_path_plot");
  auto* timeline = child<QCustomPlot>(*designer, "designer_timeline_plot");
  const auto check = [&](const char* where, Qt::Orientation expected) {
    QCoreApplication::processEvents();
    SCOPED_TRACE(std::string(where) + ": plots " + std::to_string(plots->width()) + "x" +
                 std::to_string(plots->height()));
    EXPECT_EQ(plots->orientation(), expected);
    EXPECT_EQ(test_support::label_collisions(*path), "");
    EXPECT_EQ(test_support::label_collisions(*timeline), "");
    // Neither plot is squeezed below its minimum (the splitter would clip it).
    EXPECT_GE(path->width(), path->minimumWidth());
    EXPECT_GE(timeline->width(), timeline->minimumWidth());
    EXPECT_GE(timeline->height(), timeline->minimumHeight());
  };
  // Wide (the designer on its own, or in the bottom dock): side by side.
  check("1400x860", Qt::Horizontal);
  // A side dock's shape: editor above the preview (as the main window turns it), narrow and tall.
  split->setOrientation(Qt::Vertical);
  designer->resize(480, 1400);
  split->setSizes({400, 1000});
  check("480x1400 stacked", Qt::Vertical);
  ASSERT_GT(plots->height(), plots->width());
  EXPECT_GE(timeline->y(), path->y() + path->height());  // under the path, not beside it
  // Wider than tall again, but too narrow for two plots side by side: still stacked.
  designer->resize(400, 900);
  split->setSizes({500, 400});
  check("400x900", Qt::Vertical);
  // Wider than tall and room for both: side by side.
  designer->resize(700, 900);
  split->setSizes({560, 340});
  check("700x900", Qt::Horizontal);
  EXPECT_GE(timeline->x(), path->x() + path->width());
}

TEST_F(Designer, RendersToAnImage) {
  // Set TS_DESIGNER_SCREENSHOT=dir to look at every editor (designer-<editor>.png).
  const QString out = QString::fromLocal8Bit(qgetenv("TS_DESIGNER_SCREENSHOT"));
  const auto shot = [&](const char* name) {
    QApplication::processEvents();
    const QImage image = designer->grab().toImage();
    EXPECT_EQ(image.size(), designer->size() * image.devicePixelRatio());
    if (!out.isEmpty()) {
      EXPECT_TRUE(
          image.save(QDir(out).filePath(QStringLiteral("designer-%1.png").arg(QString::fromLatin1(name)))));
    }
  };
  QString error;
  ASSERT_TRUE(designer->open_file(resource("paper_square.json"), &error));
  child<QComboBox>(*designer, "square_corners")->setCurrentIndex(1);
  type_into(child<QDoubleSpinBox>(*designer, "square_speed"), "0.35");
  shot("square");
  ASSERT_TRUE(designer->open_file(resource("paper_arcs.json"), &error));
  shot("arcs");
  set_cell(child<QTableWidget>(*designer, "arc_table"), 2, 0, "20");
  shot("invalid");
  ASSERT_TRUE(designer->open_file(resource("reverse_parking.json"), &error));
  shot("segments");
  ASSERT_TRUE(designer->open_file(resource("figure_eight.json"), &error));
  shot("eight");
  ASSERT_TRUE(designer->open_file(resource("sine_wave_expression.json"), &error));
  shot("file");
}

}  // namespace
}  // namespace ts::ui
