// TrajectoryDesigner's files: the file and edit actions, open, import a CSV table, save, save as,
// the unsaved-changes prompt and the file dialogs (both replaceable by tests).
#include <QAction>
#include <QFileDialog>
#include <QFileInfo>
#include <QKeySequence>
#include <QRegularExpression>
#include <QStyle>
#include <QUndoStack>

#include "designer_impl.hpp"
#include "trackstation/formats/trajectory_file.hpp"
#include "trackstation/formats/trajectory_writer.hpp"

namespace ts::ui {

namespace {

QMessageBox::StandardButton default_save_prompt(QWidget* parent, const QString& name) {
  QMessageBox box(QMessageBox::Warning, QObject::tr("Unsaved trajectory"),
                  QObject::tr("The trajectory \u201c%1\u201d has unsaved changes.").arg(name),
                  QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, parent);
  box.setInformativeText(QObject::tr("Save them before going on?"));
  box.setDefaultButton(QMessageBox::Save);
  return static_cast<QMessageBox::StandardButton>(box.exec());
}

}  // namespace

void TrajectoryDesigner::Impl::build_actions() {
  const auto make = [this](const QString& text, const QKeySequence& key, const QKeySequence& fallback,
                           const char* object_name, QStyle::StandardPixmap icon, auto slot) {
    auto* a = new QAction(q->style()->standardIcon(icon), text, q);
    a->setObjectName(QString::fromLatin1(object_name));
    a->setShortcut(key);
    if (a->shortcut().isEmpty()) a->setShortcut(fallback);  // some platforms have no standard key
    QObject::connect(a, &QAction::triggered, q, slot);
    q->addAction(a);
    file_actions.push_back(a);
    return a;
  };
  make(tr("&New trajectory"), QKeySequence::New, QKeySequence(Qt::CTRL | Qt::Key_N), "designer_new",
       QStyle::SP_FileIcon, [this] {
         if (q->maybe_save()) q->new_design();
       });
  make(tr("&Open trajectory\u2026"), QKeySequence::Open, QKeySequence(Qt::CTRL | Qt::Key_O), "designer_open",
       QStyle::SP_DialogOpenButton, [this] { open_with_dialog(FileDialog::kOpen); });
  make(tr("&Import CSV table\u2026"), QKeySequence(Qt::CTRL | Qt::Key_I), QKeySequence(Qt::CTRL | Qt::Key_I),
       "designer_import", QStyle::SP_FileDialogContentsView,
       [this] { open_with_dialog(FileDialog::kImportCsv); });
  make(tr("&Save trajectory"), QKeySequence::Save, QKeySequence(Qt::CTRL | Qt::Key_S), "designer_save",
       QStyle::SP_DialogSaveButton, [this] { save(); });
  make(tr("Save trajectory &as\u2026"), QKeySequence::SaveAs, QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_S),
       "designer_save_as", QStyle::SP_DialogSaveButton, [this] { save_as(); });

  QAction* undo = undo_stack->createUndoAction(q, tr("&Undo"));
  undo->setObjectName(QStringLiteral("designer_undo"));
  undo->setShortcuts(QKeySequence::Undo);
  QAction* redo = undo_stack->createRedoAction(q, tr("&Redo"));
  redo->setObjectName(QStringLiteral("designer_redo"));
  redo->setShortcuts(QKeySequence::Redo);
  if (redo->shortcut().isEmpty()) redo->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z));
  q->addAction(undo);
  q->addAction(redo);
  edit_actions = {undo, redo};
}

QString TrajectoryDesigner::Impl::choose(FileDialog kind, const QString& suggested) {
  if (file_chooser) return file_chooser(kind, suggested);
  switch (kind) {
    case FileDialog::kOpen:
      return QFileDialog::getOpenFileName(q, tr("Open trajectory"), suggested,
                                          tr("Trajectory files (*.json);;CSV tables (*.csv);;All files (*)"));
    case FileDialog::kImportCsv:
      return QFileDialog::getOpenFileName(q, tr("Import a sampled CSV table"), suggested,
                                          tr("CSV tables (*.csv);;All files (*)"));
    case FileDialog::kSaveAs:
      return QFileDialog::getSaveFileName(q, tr("Save trajectory"), suggested,
                                          tr("Trajectory files (*.json)"));
  }
  return {};
}

void TrajectoryDesigner::Impl::open_with_dialog(FileDialog kind) {
  if (!q->maybe_save()) return;
  const QString dir = file_path.isEmpty() ? QString() : QFileInfo(file_path).absolutePath();
  const QString path = choose(kind, dir);
  if (path.isEmpty()) return;
  QString error;
  const bool opened =
      kind == FileDialog::kImportCsv ? q->import_csv(path, &error) : q->open_file(path, &error);
  if (!opened) show_message(error, true);
}

bool TrajectoryDesigner::Impl::save() {
  if (file_path.isEmpty()) return save_as();
  QString error;
  if (!q->save_file(file_path, &error)) {
    show_message(error, true);
    return false;
  }
  return true;
}

bool TrajectoryDesigner::Impl::save_as() {
  QString suggested = file_path;
  if (suggested.isEmpty()) {
    QString base = QString::fromStdString(committed_design.name).trimmed();
    base.replace(QRegularExpression(QStringLiteral("[^A-Za-z0-9_.-]+")), QStringLiteral("_"));
    suggested = (base.isEmpty() ? QStringLiteral("trajectory") : base) + QStringLiteral(".json");
  }
  QString path = choose(FileDialog::kSaveAs, suggested);
  if (path.isEmpty()) return false;
  if (QFileInfo(path).suffix().isEmpty()) path += QStringLiteral(".json");
  QString error;
  if (!q->save_file(path, &error)) {
    show_message(error, true);
    return false;
  }
  return true;
}

QString TrajectoryDesigner::trajectory_name() const {
  if (!impl_->committed_design.name.empty()) return QString::fromStdString(impl_->committed_design.name);
  return impl_->file_path.isEmpty() ? tr("untitled") : QFileInfo(impl_->file_path).completeBaseName();
}

std::string TrajectoryDesigner::trajectory_json() const {
  return formats::trajectory_json(to_document(impl_->committed_design, impl_->json_dir()));
}

bool TrajectoryDesigner::import_csv(const QString& path, QString* error) {
  const std::string file = path.toStdString();
  Design d = default_design();
  try {
    (void)formats::load_table_csv(file);  // the CSV's own errors name its line and column
    d.kind = DesignKind::kFile;
    d.file_path = formats::TablePathSpec{QFileInfo(path).absoluteFilePath().toStdString(),
                                         core::DrivingDirection::kForward};
    d.name = QFileInfo(path).completeBaseName().toStdString();
    d.description = "Imported from " + QFileInfo(path).fileName().toStdString();
    d.sample_time_s = impl_->committed_design.sample_time_s;
    (void)formats::sample_trajectory_document(to_document(d), file);
  } catch (const std::exception& e) {
    if (error != nullptr) *error = QString::fromUtf8(e.what());
    return false;
  }
  impl_->load_design(d, QString(), true);
  return true;
}

bool TrajectoryDesigner::open_file(const QString& path, QString* error) {
  if (QFileInfo(path).suffix().compare(QStringLiteral("csv"), Qt::CaseInsensitive) == 0) {
    return import_csv(path, error);
  }
  const std::string file = path.toStdString();
  Design d;
  try {
    const formats::TrajectoryDocument document = formats::load_trajectory_document(file);
    (void)formats::sample_trajectory_document(document, file);
    d = design_from_document(document, file, default_design());
  } catch (const std::exception& e) {
    if (error != nullptr) *error = QString::fromUtf8(e.what());
    return false;
  }
  const std::string problem = validate_design(d);
  if (!problem.empty()) {
    if (error != nullptr) *error = QStringLiteral("%1: %2").arg(path, QString::fromStdString(problem));
    return false;
  }
  impl_->load_design(d, QFileInfo(path).absoluteFilePath(), false);
  return true;
}

bool TrajectoryDesigner::save_file(const QString& path, QString* error) {
  if (!impl_->valid) {
    if (error != nullptr) {
      *error = tr("Not saved: an editor holds invalid input (%1). Fix it or undo first.")
                   .arg(impl_->validation_message);
    }
    return false;
  }
  const QString absolute = QFileInfo(path).absoluteFilePath();
  try {
    formats::write_trajectory_file(
        absolute.toStdString(),
        to_document(impl_->committed_design, QFileInfo(absolute).absolutePath().toStdString()));
  } catch (const std::exception& e) {
    if (error != nullptr) *error = QString::fromUtf8(e.what());
    return false;
  }
  impl_->set_file_path(absolute);
  impl_->undo_stack->setClean();
  if (impl_->committed_design.kind == DesignKind::kFile)
    impl_->apply_to_editors(impl_->committed_design);  // relative file
  return true;
}

void TrajectoryDesigner::new_design() {
  impl_->load_design(default_design(), QString(), false);
}

QString TrajectoryDesigner::file_path() const {
  return impl_->file_path;
}
bool TrajectoryDesigner::is_modified() const {
  return !impl_->undo_stack->isClean();
}

bool TrajectoryDesigner::maybe_save() {
  if (!is_modified()) return true;
  const QMessageBox::StandardButton answer = impl_->save_prompt
                                                 ? impl_->save_prompt(trajectory_name())
                                                 : default_save_prompt(this, trajectory_name());
  switch (answer) {
    case QMessageBox::Save:
      return impl_->save();
    case QMessageBox::Discard:
      return true;
    default:
      return false;
  }
}

void TrajectoryDesigner::set_save_prompt(SavePrompt prompt) {
  impl_->save_prompt = std::move(prompt);
}
void TrajectoryDesigner::set_file_chooser(FileChooser chooser) {
  impl_->file_chooser = std::move(chooser);
}

}  // namespace ts::ui
