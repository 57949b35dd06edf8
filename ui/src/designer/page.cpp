#include "page.hpp"

#include <QComboBox>
#include <QLabel>

#include "spin_box.hpp"
#include "trackstation/ui/trajectory_designer.hpp"

namespace ts::ui::designer {

void watch(PageHost& host, SpinBox* spin, Field field, const QString& what) {
  QObject::connect(spin, &QDoubleSpinBox::valueChanged, host.context(), [&host, spin, field, what] {
    if (host.applying()) return;
    host.edit(what, spin->stepping() ? field : kFieldNone, spin->session());
  });
}

void watch(PageHost& host, QComboBox* combo, const QString& what) {
  QObject::connect(combo, &QComboBox::currentIndexChanged, host.context(), [&host, what] {
    if (!host.applying()) host.edit(what);
  });
}

QString tr(const char* text) {
  return TrajectoryDesigner::tr(text);
}

QLabel* make_note() {
  auto* note = new QLabel;
  note->setWordWrap(true);
  note->setStyleSheet(QStringLiteral("color: #5f6368;"));
  return note;
}

}  // namespace ts::ui::designer
