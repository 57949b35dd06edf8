#pragma once
// TrajectoryDesigner's state (private to ts_ui), shared by trajectory_designer.cpp (editors,
// validation, undo) and designer_files.cpp (open, import, save, the dialogs).
//
// Thread: Qt main thread.

#include <QFileInfo>
#include <QList>
#include <QString>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "designer_preview.hpp"
#include "page.hpp"
#include "trackstation/ui/trajectory_designer.hpp"

class QCheckBox;
class QComboBox;
class QLabel;
class QLineEdit;
class QStackedWidget;

namespace ts::ui {

struct TrajectoryDesigner::Impl : designer::PageHost {
  explicit Impl(TrajectoryDesigner* owner) : q(owner) {}
  static QString tr(const char* text) { return TrajectoryDesigner::tr(text); }

  TrajectoryDesigner* q;
  QUndoStack* undo_stack{nullptr};
  core::RobotProfile profile;
  Design committed_design = default_design();  // the last valid design (what the preview shows)
  core::Trajectory trajectory;
  core::FeasibilityReport report;
  bool valid{true};
  QString validation_message;
  QString file_path;
  SavePrompt save_prompt;
  FileChooser file_chooser;
  QList<QAction*> file_actions;
  QList<QAction*> edit_actions;

  // Widgets: the general editors and the start poses here, each preset's in its page.
  QLabel* banner{nullptr};
  QLineEdit* name{nullptr};
  QLineEdit* description{nullptr};
  designer::SpinBox* ts{nullptr};
  designer::SpinBox *start_x{nullptr}, *start_y{nullptr}, *start_theta{nullptr};
  QCheckBox* robot_enabled{nullptr};
  designer::SpinBox *robot_x{nullptr}, *robot_y{nullptr}, *robot_theta{nullptr};
  QComboBox* preset{nullptr};
  QStackedWidget* stack{nullptr};
  std::vector<std::unique_ptr<designer::PresetPage>> pages;  // in the order of DesignKind's combo
  designer::Preview* preview{nullptr};
  bool applying_design{false};  // set while the editors are filled from a design

  // PageHost.
  void edit(const QString& what, int field = designer::kFieldNone, int session = 0) override;
  void edit_to(const QString& what, const Design& candidate) override;
  bool refuse_while_invalid() override;
  const Design& committed() const override { return committed_design; }
  bool applying() const override { return applying_design; }
  std::string json_dir() const override {
    return file_path.isEmpty() ? std::string() : QFileInfo(file_path).absolutePath().toStdString();
  }
  QObject* context() override { return q; }

  // Construction.
  void build();
  QWidget* pose_row(designer::SpinBox*& x, designer::SpinBox*& y, designer::SpinBox*& theta,
                    const char* prefix, designer::Field fx, designer::Field fy, designer::Field ftheta);
  void build_actions();

  // Editing.
  std::optional<Design> read_editors(std::string* error) const;
  std::string check(const Design& d) const;
  void set_invalid(const QString& message);
  void set_valid();
  /// Marks every editor whose input differs from the last valid design (refused input) red.
  void mark_refused_input();
  void show_message(const QString& message, bool error);

  /// Makes `d` the design: editors, preview, signals. Used by undo commands and loading.
  void set_design(const Design& d);
  void apply_to_editors(const Design& d);
  void refresh_preview();
  void load_design(const Design& d, const QString& path, bool modified);
  void set_file_path(const QString& path);
  std::string sample_path_name() const { return file_path.isEmpty() ? "design" : file_path.toStdString(); }

  // Files (designer_files.cpp).
  bool save();
  bool save_as();
  void open_with_dialog(FileDialog kind);
  QString choose(FileDialog kind, const QString& suggested);
};

}  // namespace ts::ui
