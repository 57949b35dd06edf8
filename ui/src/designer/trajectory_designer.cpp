// The trajectory designer widget: editors -> candidate Design -> validation -> undo command.
// The preset pages are in *_page.cpp (page.hpp), files and dialogs in designer_files.cpp.
#include "trackstation/ui/trajectory_designer.hpp"

#include <QAction>
#include <QCheckBox>
#include <QComboBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QKeySequence>
#include <QLabel>
#include <QLineEdit>
#include <QScrollArea>
#include <QSignalBlocker>
#include <QSplitter>
#include <QStackedWidget>
#include <QStandardItemModel>
#include <QStyle>
#include <QUndoCommand>
#include <QUndoStack>
#include <QVBoxLayout>

#include <algorithm>
#include <functional>

#include "cells.hpp"
#include "designer_impl.hpp"
#include "spin_box.hpp"
#include "trackstation/formats/errors.hpp"
#include "trackstation/formats/trajectory_file.hpp"

namespace ts::ui {

namespace {

using designer::Field;
using designer::SpinBox;
using formats::AngleValue;

/// Preset combo order (the order of the pages).
constexpr DesignKind kKinds[] = {DesignKind::kSquare, DesignKind::kArcSequence, DesignKind::kSegments,
                                 DesignKind::kFigureEight, DesignKind::kFile};
int kind_index(DesignKind kind) {
  for (int i = 0; i < 5; ++i) {
    if (kKinds[i] == kind) return i;
  }
  return 0;
}

/// One user edit: the designs before and after (undo and redo restore them exactly). Spin-box
/// drags of one field in one session merge into one command.
class DesignCommand : public QUndoCommand {
 public:
  using Apply = std::function<void(const Design&)>;
  DesignCommand(Apply apply, Design before, Design after, const QString& text, int field, int session)
      : QUndoCommand(text),
        apply_(std::move(apply)),
        before_(std::move(before)),
        after_(std::move(after)),
        field_(field),
        session_(session) {}
  void undo() override { apply_(before_); }
  void redo() override { apply_(after_); }
  int id() const override { return field_ > 0 ? field_ : -1; }
  bool mergeWith(const QUndoCommand* other) override {
    const auto* o = static_cast<const DesignCommand*>(other);
    if (o->field_ != field_ || o->session_ != session_) return false;
    after_ = o->after_;
    setObsolete(after_ == before_);
    return true;
  }

 private:
  Apply apply_;
  Design before_, after_;
  int field_;
  int session_;
};

}  // namespace

// ---- construction ----------------------------------------------------------------------------

QWidget* TrajectoryDesigner::Impl::pose_row(SpinBox*& x, SpinBox*& y, SpinBox*& theta, const char* prefix,
                                            Field fx, Field fy, Field ftheta) {
  auto* row = new QWidget;
  auto* layout = new QHBoxLayout(row);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->setSpacing(4);
  const QString p = QString::fromLatin1(prefix);
  x = new SpinBox((p + "_x").toLatin1().constData(), -1000, 1000, 3, 0.1, QStringLiteral(" m"));
  y = new SpinBox((p + "_y").toLatin1().constData(), -1000, 1000, 3, 0.1, QStringLiteral(" m"));
  theta = new SpinBox((p + "_theta").toLatin1().constData(), -3600, 3600, 2, 5, QStringLiteral("\u00b0"));
  x->setToolTip(tr("x [m]"));
  y->setToolTip(tr("y [m]"));
  theta->setToolTip(tr("heading \u03b8 [degrees], counter-clockwise from +x"));
  for (SpinBox* s : {x, y, theta}) layout->addWidget(s, 1);
  const QString what = p == "start" ? tr("reference start") : tr("robot start");
  designer::watch(*this, x, fx, tr("Change %1 x").arg(what));
  designer::watch(*this, y, fy, tr("Change %1 y").arg(what));
  designer::watch(*this, theta, ftheta, tr("Change %1 heading").arg(what));
  return row;
}

void TrajectoryDesigner::Impl::build() {
  banner = new QLabel;
  banner->setObjectName(QStringLiteral("designer_message"));
  banner->setWordWrap(true);
  banner->setTextInteractionFlags(Qt::TextSelectableByMouse);
  banner->setVisible(false);

  // General.
  auto* general = new QGroupBox(tr("Trajectory"));
  auto* general_form = new QFormLayout(general);
  name = new QLineEdit;
  name->setObjectName(QStringLiteral("trajectory_name"));
  description = new QLineEdit;
  description->setObjectName(QStringLiteral("trajectory_description"));
  description->setPlaceholderText(tr("optional"));
  ts = new SpinBox("sample_time", -10, 10, 4, 0.01, QStringLiteral(" s"));
  ts->setToolTip(tr("Sample time Ts: the reference is sampled at t = k Ts"));
  general_form->addRow(tr("Name"), name);
  general_form->addRow(tr("Description"), description);
  general_form->addRow(tr("Sample time Ts"), ts);
  QObject::connect(name, &QLineEdit::editingFinished, q, [this] {
    if (!applying_design) edit(tr("Rename the trajectory"));
  });
  QObject::connect(description, &QLineEdit::editingFinished, q, [this] {
    if (!applying_design) edit(tr("Change the description"));
  });
  designer::watch(*this, ts, designer::kFieldTs, tr("Change sample time"));

  // Path.
  auto* path = new QGroupBox(tr("Path"));
  auto* path_layout = new QVBoxLayout(path);
  preset = new QComboBox;
  preset->setObjectName(QStringLiteral("preset"));
  preset->addItem(tr("Square"));
  preset->addItem(tr("Arc sequence (paper, Section VI)"));
  preset->addItem(tr("Segment list"));
  preset->addItem(tr("Figure eight"));
  preset->addItem(tr("Loaded path (read-only)"));
  path_layout->addWidget(preset);
  stack = new QStackedWidget;
  pages.push_back(designer::make_square_page(*this));
  pages.push_back(designer::make_arc_sequence_page(*this));
  pages.push_back(designer::make_segment_page(*this));
  pages.push_back(designer::make_figure_eight_page(*this));
  pages.push_back(designer::make_file_page(*this));
  for (const auto& page : pages) stack->addWidget(page->widget());
  path_layout->addWidget(stack, 1);
  designer::watch(*this, preset, tr("Choose a preset"));

  // Poses.
  auto* poses = new QGroupBox(tr("Start"));
  auto* poses_form = new QFormLayout(poses);
  QWidget* start_row = pose_row(start_x, start_y, start_theta, "start", designer::kFieldStartX,
                                designer::kFieldStartY, designer::kFieldStartTheta);
  start_row->setToolTip(tr("Where the reference starts (for curves: where their frame is placed)"));
  robot_enabled = new QCheckBox(tr("Robot starts at"));
  robot_enabled->setObjectName(QStringLiteral("robot_enabled"));
  robot_enabled->setToolTip(tr("Otherwise the run decides where the robot starts"));
  QWidget* robot_row = pose_row(robot_x, robot_y, robot_theta, "robot", designer::kFieldRobotX,
                                designer::kFieldRobotY, designer::kFieldRobotTheta);
  poses_form->addRow(tr("Reference"), start_row);
  poses_form->addRow(robot_enabled, robot_row);
  QObject::connect(robot_enabled, &QCheckBox::toggled, q, [this] {
    if (!applying_design)
      edit(robot_enabled->isChecked() ? tr("Set the robot's start") : tr("Clear the robot's start"));
  });

  auto* editor = new QWidget;
  auto* editor_layout = new QVBoxLayout(editor);
  editor_layout->setContentsMargins(6, 6, 6, 6);
  editor_layout->addWidget(banner);
  editor_layout->addWidget(general);
  editor_layout->addWidget(poses);
  editor_layout->addWidget(path, 1);
  auto* scroll = new QScrollArea;
  scroll->setObjectName(QStringLiteral("designer_editor"));
  scroll->setWidget(editor);
  scroll->setWidgetResizable(true);
  scroll->setFrameShape(QFrame::NoFrame);
  // The form scrolls (both ways) rather than widening the dock: the main window fits a 1366 px screen.
  scroll->setMinimumWidth(340);
  scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAsNeeded);

  preview = new designer::Preview;

  auto* split = new QSplitter(Qt::Horizontal);
  split->setObjectName(QStringLiteral("designer_splitter"));
  split->addWidget(scroll);
  split->addWidget(preview);
  split->setStretchFactor(0, 0);
  split->setStretchFactor(1, 1);
  split->setChildrenCollapsible(false);
  auto* layout = new QVBoxLayout(q);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(split);
}

// ---- editing ---------------------------------------------------------------------------------

namespace {

formats::PoseValue read_pose(const SpinBox* x, const SpinBox* y, const SpinBox* theta,
                             const formats::PoseValue& base) {
  formats::PoseValue p = base;
  p.x_m = x->exact_value();
  p.y_m = y->exact_value();
  if (theta->changed()) p.theta = AngleValue::from_deg(theta->value());
  return p;
}

}  // namespace

std::optional<Design> TrajectoryDesigner::Impl::read_editors(std::string* error) const {
  Design d = committed_design;
  d.name = name->text().trimmed().toStdString();
  d.description = description->text().trimmed().toStdString();
  d.sample_time_s = ts->exact_value();
  d.reference_start = read_pose(start_x, start_y, start_theta, committed_design.reference_start);
  if (robot_enabled->isChecked()) {
    const formats::PoseValue shown{robot_x->exact_value(), robot_y->exact_value(),
                                   AngleValue::from_deg(robot_theta->exact_value())};
    d.robot_initial =
        read_pose(robot_x, robot_y, robot_theta, committed_design.robot_initial.value_or(shown));
  } else {
    d.robot_initial.reset();
  }
  d.kind = kKinds[std::clamp(preset->currentIndex(), 0, 4)];
  for (const auto& page : pages) {
    if (!page->write(d, error)) return std::nullopt;
  }
  return d;
}

std::string TrajectoryDesigner::Impl::check(const Design& d) const {
  std::string problem = validate_design(d);
  if (!problem.empty()) return problem;
  try {
    (void)formats::sample_trajectory_document(to_document(d), sample_path_name());
  } catch (const formats::FormatError& e) {
    return e.reason();
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

void TrajectoryDesigner::Impl::edit(const QString& what, int field, int session) {
  std::string problem;
  const std::optional<Design> candidate = read_editors(&problem);
  if (candidate && problem.empty()) problem = check(*candidate);
  if (!problem.empty()) {
    set_invalid(QString::fromStdString(problem));
    return;
  }
  set_valid();
  if (*candidate == committed_design) return;
  undo_stack->push(new DesignCommand([this](const Design& d) { set_design(d); }, committed_design, *candidate,
                                     what, field, session));
}

void TrajectoryDesigner::Impl::edit_to(const QString& what, const Design& candidate) {
  const std::string problem = check(candidate);
  if (!problem.empty()) {
    set_invalid(QString::fromStdString(problem));
    return;
  }
  set_valid();
  if (candidate == committed_design) return;
  undo_stack->push(new DesignCommand([this](const Design& d) { set_design(d); }, committed_design, candidate,
                                     what, designer::kFieldNone, 0));
}

bool TrajectoryDesigner::Impl::refuse_while_invalid() {
  if (valid) return false;
  show_message(tr("Fix the invalid input first: %1").arg(validation_message), true);
  return true;
}

void TrajectoryDesigner::Impl::show_message(const QString& message, bool error) {
  banner->setText(message);
  banner->setStyleSheet(
      error ? QStringLiteral("QLabel { background: #fdecea; color: #8c1d18; border: 1px solid "
                             "#f1aeb5; border-radius: 4px; padding: 6px; }")
            : QStringLiteral("QLabel { background: #e8f1fb; color: #0b3d6e; border: 1px solid "
                             "#a9c8ec; border-radius: 4px; padding: 6px; }"));
  banner->setVisible(!message.isEmpty());
}

void TrajectoryDesigner::Impl::set_invalid(const QString& message) {
  valid = false;
  validation_message = message;
  show_message(tr("%1. The preview keeps the last valid design.").arg(message), true);
  mark_refused_input();
}

void TrajectoryDesigner::Impl::set_valid() {
  valid = true;
  validation_message.clear();
  show_message(QString(), false);
  mark_refused_input();
}

void TrajectoryDesigner::Impl::mark_refused_input() {
  for (QDoubleSpinBox* box : q->findChildren<QDoubleSpinBox*>()) {
    auto* spin = dynamic_cast<SpinBox*>(box);
    if (spin == nullptr) continue;
    if (!valid && spin->changed()) {
      QPalette palette = spin->palette();
      palette.setColor(QPalette::Base, designer::kRefusedInput);
      spin->setPalette(palette);
    } else {
      spin->setPalette(QPalette());
    }
  }
  for (const auto& page : pages) page->mark_refused(!valid);
}

// ---- showing a design ------------------------------------------------------------------------

void TrajectoryDesigner::Impl::apply_to_editors(const Design& d) {
  applying_design = true;
  {
    const QSignalBlocker b1(name), b2(description), b3(robot_enabled), b4(preset);
    name->setText(QString::fromStdString(d.name));
    name->setCursorPosition(0);
    description->setText(QString::fromStdString(d.description));
    description->setCursorPosition(0);
    description->setToolTip(QString::fromStdString(d.description));
    ts->set_exact(d.sample_time_s);
    start_x->set_exact(d.reference_start.x_m);
    start_y->set_exact(d.reference_start.y_m);
    start_theta->set_exact(designer::deg_of(d.reference_start.theta));
    robot_enabled->setChecked(d.robot_initial.has_value());
    if (d.robot_initial) {
      robot_x->set_exact(d.robot_initial->x_m);
      robot_y->set_exact(d.robot_initial->y_m);
      robot_theta->set_exact(designer::deg_of(d.robot_initial->theta));
    } else {
      // Keep what the spin boxes show, but as the base of the next read.
      robot_x->set_exact(robot_x->value());
      robot_y->set_exact(robot_y->value());
      robot_theta->set_exact(robot_theta->value());
    }
    for (SpinBox* s : {robot_x, robot_y, robot_theta}) s->setEnabled(d.robot_initial.has_value());

    auto* model = qobject_cast<QStandardItemModel*>(preset->model());
    if (model != nullptr) model->item(4)->setEnabled(d.file_path.has_value());
    preset->setCurrentIndex(kind_index(d.kind));
    stack->setCurrentIndex(kind_index(d.kind));
    for (const auto& page : pages) page->read(d);
  }
  applying_design = false;
}

void TrajectoryDesigner::Impl::refresh_preview() {
  try {
    trajectory =
        formats::sample_trajectory_document(to_document(committed_design), sample_path_name()).trajectory;
  } catch (const std::exception& e) {
    // Cannot happen for a committed design (it was sampled before), except when a table's CSV
    // vanished since: keep the previous samples and say so.
    show_message(tr("Cannot sample the design: %1").arg(QString::fromUtf8(e.what())), true);
    return;
  }
  report = core::check_feasibility(trajectory, profile.geometry, profile.limits);
  preview->show_trajectory(trajectory, report, profile);
}

void TrajectoryDesigner::Impl::set_design(const Design& d) {
  committed_design = d;
  apply_to_editors(d);
  set_valid();
  refresh_preview();
  emit q->trajectory_changed();
}

void TrajectoryDesigner::Impl::set_file_path(const QString& path) {
  if (path == file_path) return;
  file_path = path;
  emit q->file_path_changed(path);
}

void TrajectoryDesigner::Impl::load_design(const Design& d, const QString& path, bool modified) {
  undo_stack->clear();
  set_file_path(path);
  set_design(d);
  if (modified) {
    undo_stack->resetClean();
  } else {
    undo_stack->setClean();
  }
}

// ---------------------------------------------------------------------------------------------

TrajectoryDesigner::TrajectoryDesigner(QWidget* parent)
    : QWidget(parent), impl_(std::make_unique<Impl>(this)) {
  setObjectName(QStringLiteral("trajectory_designer"));
  impl_->undo_stack = new QUndoStack(this);
  impl_->build();
  impl_->build_actions();
  connect(impl_->undo_stack, &QUndoStack::cleanChanged, this,
          [this](bool clean) { emit modified_changed(!clean); });
  impl_->set_design(impl_->committed_design);
}

TrajectoryDesigner::~TrajectoryDesigner() {
  // The undo commands and the editors' connections point at impl_: everything goes before it.
  impl_->applying_design = true;
  impl_->undo_stack->clear();
  qDeleteAll(findChildren<QWidget*>(QString(), Qt::FindDirectChildrenOnly));
}

void TrajectoryDesigner::set_robot_profile(const core::RobotProfile& profile) {
  impl_->profile = profile;
  impl_->refresh_preview();
  emit trajectory_changed();
}

const core::RobotProfile& TrajectoryDesigner::robot_profile() const {
  return impl_->profile;
}
bool TrajectoryDesigner::is_valid() const {
  return impl_->valid;
}
QString TrajectoryDesigner::validation_message() const {
  return impl_->validation_message;
}
core::Trajectory TrajectoryDesigner::trajectory() const {
  return impl_->trajectory;
}
const core::FeasibilityReport& TrajectoryDesigner::feasibility() const {
  return impl_->report;
}
const Design& TrajectoryDesigner::design() const {
  return impl_->committed_design;
}
QUndoStack* TrajectoryDesigner::undo_stack() {
  return impl_->undo_stack;
}
QList<QAction*> TrajectoryDesigner::file_actions() {
  return impl_->file_actions;
}
QList<QAction*> TrajectoryDesigner::edit_actions() {
  return impl_->edit_actions;
}

}  // namespace ts::ui
