#pragma once
// RunPanel: Upload (progress, the verified hash), Start (uploading first when nothing is verified
// on the robot yet), Stop, and the run's state, on a
// StationController. What to upload comes from a request provider (the main window: the designer's
// trajectory, the gains panel's gains, the robot profile); a provider that fails refuses the upload
// with its message. The emergency stop is not here: it is the window's always-visible button.
//
// The bar says what is loaded and how far it is on the robot: "paper_square: 801 samples, not
// uploaded", "paper_square: upload 120 / 801 chunks", "paper_square: 801 samples uploaded, hash
// verified". A trajectory changed after its upload, or a new connection, is "not uploaded" again.
//
// Thread: the GUI thread.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>

#include <QWidget>

#include "trackstation/ui/window/station_controller.hpp"

class QLabel;
class QProgressBar;
class QPushButton;

namespace ts::ui::window {

class RunPanel : public QWidget {
  Q_OBJECT
 public:
  using RequestProvider = std::function<std::optional<RunRequest>(QString* error)>;
  RunPanel(StationController& controller, RequestProvider provider, QWidget* parent = nullptr);

  /// What the designer holds now (the main window calls it on every change): its name and samples.
  void set_trajectory(const QString& name, std::size_t samples);
  /// The same trajectory under another name (saved as another file).
  void set_trajectory_name(const QString& name);
  /// The bar's text as shown.
  QString progress_text() const;

  bool upload();
  /// Starts the verified upload; with nothing verified yet, uploads first and starts when verified.
  bool start();
  void stop();
  const QString& message() const { return message_; }
  QString hash_text() const;
  QPushButton* upload_button() const { return upload_; }
  QPushButton* start_button() const { return start_; }
  QPushButton* stop_button() const { return stop_; }

 private:
  void set_message(const QString& text, bool error);
  void update_buttons();
  void update_bar();

  StationController& controller_;
  RequestProvider provider_;
  QPushButton *upload_, *start_, *stop_;
  QProgressBar* progress_;
  QLabel *hash_, *state_, *message_label_;
  QString message_;
  bool start_when_ready_ = false;
  // The designer's trajectory; revision_ counts its changes.
  QString name_;
  std::size_t samples_ = 0;
  std::uint64_t revision_ = 0;
  // The upload on this connection: the revision it sent, chunks acknowledged of total, verified.
  std::optional<std::uint64_t> uploaded_revision_;
  int acked_ = 0, total_ = 0;
  bool verified_ = false;
};

}  // namespace ts::ui::window
