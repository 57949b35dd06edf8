// LivePlots driven like the GUI drives it: telemetry of the paper square appended, the cursor, follow
// mode, zoom and pan by real mouse input, export, and a rendered picture of the whole widget.
#include "trackstation/ui/live_plots.hpp"

#include <cmath>
#include <map>

#include <gtest/gtest.h>
#include <QApplication>
#include <QDir>
#include <QFile>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>
#include <QWheelEvent>

#include <qcustomplot.h>

#include "trackstation/fixtures/square_run.hpp"

namespace ts::ui {
namespace {

using Column = TelemetryBuffer::Column;

const testing::SquareRun& square() {
  static const testing::SquareRun run = testing::square_run();
  return run;
}

/// A shown LivePlots (offscreen) of 1400 x 800 with the square's reference loaded.
struct Fixture {
  LivePlots plots;
  Fixture() {
    plots.resize(1400, 800);
    plots.set_robot_profile(core::RobotProfile{});
    plots.set_reference(square().trajectory);
    plots.show();
    EXPECT_TRUE(QTest::qWaitForWindowExposed(&plots));
  }
  QCPAxisRect* rect(const char* which, int i = 0) { return plots.plot(which)->axisRect(i); }
  QPoint point_at(const char* which, double t_s, int i = 0) {
    QCPAxisRect* r = rect(which, i);
    return QPoint(static_cast<int>(std::lround(r->axis(QCPAxis::atBottom)->coordToPixel(t_s))),
                  r->center().y());
  }
};

QCPGraph* graph_named(QCustomPlot* plot, const QString& name, int rect = 0) {
  for (int i = 0; i < plot->graphCount(); ++i) {
    QCPGraph* g = plot->graph(i);
    if (g->name() == name && g->keyAxis()->axisRect() == plot->axisRect(rect)) return g;
  }
  return nullptr;
}

QCPCurve* curve_named(QCustomPlot* plot, const QString& name) {
  for (int i = 0; i < plot->plottableCount(); ++i) {
    if (auto* c = qobject_cast<QCPCurve*>(plot->plottable(i)); c != nullptr && c->name() == name) return c;
  }
  return nullptr;
}

/// Centroid of the glyph triangle's three corners.
QPointF glyph_centre(LivePlots& plots) {
  QCPCurve* glyph = curve_named(plots.plot("xy"), "robot at t");
  EXPECT_NE(glyph, nullptr);
  QPointF c;
  int k = 0;
  for (auto it = glyph->data()->constBegin(); it != glyph->data()->constEnd() && k < 3; ++it, ++k)
    c += QPointF(it->key, it->value);
  return k == 3 ? c / 3.0 : QPointF(std::nan(""), std::nan(""));
}

TEST(LivePlots, HoldsTheAppendedRun) {
  Fixture f;
  f.plots.set_follow(false);
  f.plots.append_many(square().telemetry);
  f.plots.replot_now();
  ASSERT_EQ(f.plots.buffer().size(), square().telemetry.size());
  // The time axes span the run; every series has data from its first to its last sample.
  const QCPRange tr = f.rect("velocity")->axis(QCPAxis::atBottom)->range();
  EXPECT_NEAR(tr.lower, 0.0, 1e-9);
  EXPECT_NEAR(tr.upper, 80.0, 1e-9);
  for (const char* which : {"velocity", "errors"}) {
    QCustomPlot* p = f.plots.plot(which);
    for (int i = 0; i < p->graphCount(); ++i) {
      QCPGraph* g = p->graph(i);
      ASSERT_FALSE(g->data()->isEmpty()) << which << " " << g->name().toStdString();
      EXPECT_NEAR(g->data()->constBegin()->key, 0.0, 1e-9);
      EXPECT_NEAR((g->data()->constEnd() - 1)->key, 80.0, 1e-9);
    }
  }
  // The commanded v plotted is the telemetry's, the reference is the trajectory's feedforward.
  QCPGraph* cmd = graph_named(f.plots.plot("velocity"), "commanded");
  ASSERT_NE(cmd, nullptr);
  bool found = false;
  const QCPRange vr = cmd->getValueRange(found);
  ASSERT_TRUE(found);
  const auto [lo, hi] = f.plots.buffer().min_max(Column::kVCmd, 0, f.plots.buffer().size());
  EXPECT_DOUBLE_EQ(vr.lower, lo);
  EXPECT_DOUBLE_EQ(vr.upper, hi);
  QCPGraph* ref = graph_named(f.plots.plot("velocity"), "reference");
  ASSERT_NE(ref, nullptr);
  EXPECT_EQ(ref->data()->size(), static_cast<int>(square().trajectory.samples.size()));
  // The robot path ends where the telemetry ends, the reference path is the trajectory's square.
  QCPCurve* robot = curve_named(f.plots.plot("xy"), "robot");
  ASSERT_NE(robot, nullptr);
  ASSERT_GT(robot->data()->size(), 100);
  EXPECT_NEAR((robot->data()->constEnd() - 1)->key, square().telemetry.back().x_m, 0.01);
  bool fk = false;
  const QCPRange rx = curve_named(f.plots.plot("xy"), "reference")->getKeyRange(fk);
  EXPECT_NEAR(rx.lower, 0.0, 1e-6);
  EXPECT_NEAR(rx.upper, 2.0, 1e-6);
}

TEST(LivePlots, AnHourIsDecimatedToThePixelWidthWithTheExactEnvelope) {
  Fixture f;
  f.plots.set_follow(false);
  f.plots.append_many(testing::long_run(square(), 1200.0));  // 20 minutes, 120,000 samples
  f.plots.replot_now();
  QCPGraph* e2 = graph_named(f.plots.plot("errors"), QString::fromUtf8("e\u2082 lateral"));
  ASSERT_NE(e2, nullptr);
  const int width = f.rect("errors")->width();
  EXPECT_LE(e2->data()->size(), 4 * width + 2);
  EXPECT_GT(e2->data()->size(), width);
  bool found = false;
  const QCPRange vr = e2->getValueRange(found);
  const auto [lo, hi] = f.plots.buffer().min_max(Column::kE2, 0, f.plots.buffer().size());
  EXPECT_DOUBLE_EQ(vr.lower, lo);
  EXPECT_DOUBLE_EQ(vr.upper, hi);
  // The value axis shows the whole envelope.
  const QCPRange axis = f.rect("errors")->axis(QCPAxis::atLeft)->range();
  EXPECT_LT(axis.lower, lo);
  EXPECT_GT(axis.upper, hi);
}

TEST(LivePlots, TheCursorMovesTheGlyphAndTheLines) {
  Fixture f;
  f.plots.set_follow(false);
  f.plots.append_many(square().telemetry);
  f.plots.replot_now();
  // No cursor: the glyph shows the newest sample.
  QPointF g = glyph_centre(f.plots);
  const auto& last = square().telemetry.back();
  EXPECT_NEAR(g.x(), last.x_m, 0.05);
  EXPECT_NEAR(g.y(), last.y_m, 0.05);
  for (double t : {10.0, 30.0, 50.0}) {
    f.plots.set_cursor_time(t);
    f.plots.replot_now();
    const auto& s = square().telemetry[static_cast<std::size_t>(t * 100)];
    g = glyph_centre(f.plots);
    EXPECT_NEAR(g.x(), s.x_m, 0.05) << t;
    EXPECT_NEAR(g.y(), s.y_m, 0.05) << t;
    double x = 0, y = 0, th = 0;
    ASSERT_TRUE(f.plots.glyph_pose(&x, &y, &th));
    EXPECT_FLOAT_EQ(static_cast<float>(th), s.theta_rad);
    // Every time rect draws the cursor line at t.
    for (const char* which : {"velocity", "errors"}) {
      QCustomPlot* p = f.plots.plot(which);
      int lines_at_t = 0;
      for (int i = 0; i < p->itemCount(); ++i) {
        auto* line = qobject_cast<QCPItemStraightLine*>(p->item(i));
        if (line != nullptr && line->visible() && line->point1->coords().x() == t) ++lines_at_t;
      }
      EXPECT_EQ(lines_at_t, 2) << which;
    }
    // The readout in the velocity plot's top rect: the time, the telemetry's values, the reference.
    QString readout;
    QCustomPlot* v = f.plots.plot("velocity");
    for (int i = 0; i < v->itemCount(); ++i) {
      auto* text = qobject_cast<QCPItemText*>(v->item(i));
      if (text != nullptr && text->visible() && text->text().startsWith("t = ")) readout = text->text();
    }
    EXPECT_TRUE(readout.startsWith(QString("t = %1 s").arg(t, 0, 'f', 2))) << readout.toStdString();
    EXPECT_TRUE(readout.contains(QString("cmd %1").arg(static_cast<double>(s.v_cmd_mps), 0, 'f', 3)))
        << readout.toStdString();
    EXPECT_TRUE(readout.contains("ref 0.100")) << readout.toStdString();
  }
  EXPECT_DOUBLE_EQ(f.plots.cursor_time(), 50.0);
}

TEST(LivePlots, AClickOnATimePlotSetsTheCursorAndArrowKeysStepIt) {
  Fixture f;
  f.plots.set_follow(false);
  f.plots.append_many(square().telemetry);
  f.plots.replot_now();
  QSignalSpy spy(&f.plots, &LivePlots::cursor_time_changed);
  const QPoint at = f.point_at("errors", 42.0, 1);
  QTest::mouseClick(f.plots.plot("errors"), Qt::LeftButton, Qt::NoModifier, at);
  ASSERT_EQ(spy.count(), 1);
  const double t = spy.takeFirst().at(0).toDouble();
  const double s_per_px = 80.0 / f.rect("errors")->width();
  EXPECT_NEAR(t, 42.0, 2 * s_per_px);
  EXPECT_DOUBLE_EQ(f.plots.cursor_time(), t);
  // The time axis did not move (a click is not a pan).
  EXPECT_NEAR(f.rect("errors")->axis(QCPAxis::atBottom)->range().upper, 80.0, 1e-9);
  QTest::keyClick(f.plots.plot("errors"), Qt::Key_Right);
  ASSERT_EQ(spy.count(), 1);
  EXPECT_NEAR(spy.takeFirst().at(0).toDouble(), t + 0.01, 1e-9);
  QTest::keyClick(f.plots.plot("errors"), Qt::Key_Home);
  EXPECT_DOUBLE_EQ(f.plots.cursor_time(), 0.0);
  // The glyph went with it: the robot's start.
  const QPointF g = glyph_centre(f.plots);
  EXPECT_NEAR(g.y(), -0.5, 0.05);
}

TEST(LivePlots, FollowModeKeepsTheTimeAxisOnTheNewestSample) {
  Fixture f;
  ASSERT_TRUE(f.plots.follow());  // the default: a live run
  f.plots.set_follow_window_s(10.0);
  const auto& tel = square().telemetry;
  f.plots.append_many({tel.begin(), tel.begin() + 501});  // 0..5 s: the window is not full yet
  f.plots.replot_now();
  QCPRange r = f.rect("velocity")->axis(QCPAxis::atBottom)->range();
  EXPECT_NEAR(r.lower, 0.0, 1e-9);
  EXPECT_NEAR(r.size(), 10.2, 1e-9);
  f.plots.append_many({tel.begin() + 501, tel.begin() + 3001});  // up to 30 s
  f.plots.replot_now();
  r = f.rect("errors", 1)->axis(QCPAxis::atBottom)->range();
  EXPECT_NEAR(r.lower, 20.0, 1e-9);
  EXPECT_NEAR(r.upper, 30.2, 1e-9);
  // All four time axes agree.
  for (const char* which : {"velocity", "errors"}) {
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(f.rect(which, i)->axis(QCPAxis::atBottom)->range(), r);
    }
  }
  // Off: the whole run.
  QSignalSpy spy(&f.plots, &LivePlots::follow_changed);
  f.plots.set_follow(false);
  f.plots.replot_now();
  EXPECT_EQ(spy.count(), 1);
  r = f.rect("velocity")->axis(QCPAxis::atBottom)->range();
  EXPECT_NEAR(r.lower, 0.0, 1e-9);
  EXPECT_NEAR(r.upper, 80.0, 1e-9);  // the reference's end
}

TEST(LivePlots, WheelZoomsTimeDragPansAndLeavesFollowResetViewRestores) {
  Fixture f;
  f.plots.set_follow(false);
  f.plots.append_many(square().telemetry);
  f.plots.replot_now();
  QCustomPlot* v = f.plots.plot("velocity");
  const QPoint centre = f.point_at("velocity", 40.0);
  QWheelEvent wheel(QPointF(centre), QPointF(v->mapToGlobal(centre)), QPoint(), QPoint(0, 120), Qt::NoButton,
                    Qt::NoModifier, Qt::NoScrollPhase, false);
  QApplication::sendEvent(v, &wheel);
  f.plots.replot_now();
  const QCPRange zoomed = f.rect("errors", 1)->axis(QCPAxis::atBottom)->range();
  EXPECT_LT(zoomed.size(), 80.0 * 0.95);  // zoomed in, and the other plot followed
  EXPECT_GT(zoomed.lower, 0.0);
  EXPECT_LT(zoomed.upper, 80.0);
  // Drag to the right: earlier times come into view.
  f.plots.set_follow(true);
  f.plots.replot_now();
  QTest::mousePress(v, Qt::LeftButton, Qt::NoModifier, centre);
  QTest::mouseMove(v, centre + QPoint(100, 0));
  QTest::mouseRelease(v, Qt::LeftButton, Qt::NoModifier, centre + QPoint(100, 0));
  EXPECT_FALSE(f.plots.follow());
  // Reset view: the whole run again.
  f.plots.reset_view();
  const QCPRange reset = f.rect("velocity")->axis(QCPAxis::atBottom)->range();
  EXPECT_NEAR(reset.lower, 0.0, 1e-9);
  EXPECT_NEAR(reset.upper, 80.0, 1e-9);
}

TEST(LivePlots, XyKeepsEqualScalesOnResizeAndZoom) {
  Fixture f;
  f.plots.append_many(square().telemetry);
  f.plots.replot_now();
  auto ratio = [&] {
    QCPAxisRect* r = f.rect("xy");
    const double mx = r->axis(QCPAxis::atBottom)->range().size() / r->width();
    const double my = r->axis(QCPAxis::atLeft)->range().size() / r->height();
    return mx / my;
  };
  EXPECT_NEAR(ratio(), 1.0, 1e-6);
  f.plots.resize(1000, 900);
  QApplication::processEvents();
  f.plots.replot_now();
  EXPECT_NEAR(ratio(), 1.0, 1e-6);
  QCustomPlot* xy = f.plots.plot("xy");
  const QPoint c = f.rect("xy")->center();
  QWheelEvent wheel(QPointF(c), QPointF(xy->mapToGlobal(c)), QPoint(), QPoint(0, 240), Qt::NoButton,
                    Qt::NoModifier, Qt::NoScrollPhase, false);
  QApplication::sendEvent(xy, &wheel);
  f.plots.replot_now();
  EXPECT_NEAR(ratio(), 1.0, 1e-6);
  const double zoomed_span = f.rect("xy")->axis(QCPAxis::atBottom)->range().size();
  f.plots.resize(1300, 700);  // a resize keeps the user's zoom (metres per pixel)
  QApplication::processEvents();
  f.plots.replot_now();
  EXPECT_NEAR(ratio(), 1.0, 1e-6);
  EXPECT_GT(f.rect("xy")->axis(QCPAxis::atBottom)->range().size(), zoomed_span * 0.5);
}

// In a narrow dock the legends wrap into more rows instead of clipping their entries.
TEST(LivePlots, NarrowPlotsWrapTheirLegends) {
  for (int width : {1400, 620}) {
    LivePlots plots;
    plots.resize(width, 700);
    plots.set_reference(square().trajectory);
    plots.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&plots));
    plots.append_many(square().telemetry);
    plots.replot_all();
    const QString out = qEnvironmentVariable("TS_UI_PLOTS_NARROW_PNG");  // to look at it
    if (width < 1000 && !out.isEmpty()) {
      ASSERT_TRUE(plots.grab().save(out));
    }
    for (const char* which : {"xy", "velocity", "errors"}) {
      QCustomPlot* p = plots.plot(which);
      for (QCPLayoutElement* e : p->plotLayout()->elements(true)) {
        auto* legend = qobject_cast<QCPLegend*>(e);
        if (legend == nullptr) continue;
        for (int i = 0; i < legend->elementCount(); ++i) {
          QCPLayoutElement* item = legend->elementAt(i);
          if (item == nullptr) continue;  // an empty cell of the wrapped grid
          EXPECT_GE(item->outerRect().width(), item->minimumOuterSizeHint().width())
              << which << " at " << width << " px: entry " << i << " clipped";
          EXPECT_LE(item->outerRect().right(), p->width()) << which << " at " << width << " px";
        }
      }
    }
  }
}

TEST(LivePlots, EventsAndSegmentsAreMarkedOnTheTimePlots) {
  Fixture f;
  f.plots.replot_now();
  const int before = f.plots.plot("velocity")->itemCount();  // cursor lines and segment starts
  f.plots.set_events({{5.0, "start"}, {60.5, "emergency stop"}});
  f.plots.replot_now();
  QCustomPlot* v = f.plots.plot("velocity");
  int labels = 0;
  for (int i = 0; i < v->itemCount(); ++i) {
    if (auto* text = qobject_cast<QCPItemText*>(v->item(i));
        text != nullptr && text->text() == "emergency stop") {
      ++labels;
      EXPECT_DOUBLE_EQ(text->position->coords().x(), 60.5);
    }
  }
  EXPECT_EQ(labels, 1);
  EXPECT_EQ(v->itemCount(), before + 2 * 2 + 1 + 1);  // a line per event per rect, two labels
  f.plots.set_events({});
  f.plots.replot_now();
  EXPECT_EQ(v->itemCount(), before);
}

/// The event labels' boxes on the plot (pixels), by text.
std::map<QString, QRectF> event_label_boxes(QCustomPlot* plot) {
  std::map<QString, QRectF> boxes;
  plot->replot();
  for (int i = 0; i < plot->itemCount(); ++i) {
    auto* text = qobject_cast<QCPItemText*>(plot->item(i));
    if (text == nullptr || !text->visible() || text->text().isEmpty() || text->text().startsWith("t = "))
      continue;
    boxes[text->text()] = QRectF(text->topLeft->pixelPosition(), text->bottomRight->pixelPosition());
  }
  return boxes;
}

// Regression (issue 13): at an emergency stop "estop" and "ended" come at the same time and their
// labels were drawn over each other. Overlapping labels are stacked, each readable.
TEST(LivePlots, EventLabelsAtTheSameTimeAreStackedNotOverdrawn) {
  Fixture f;
  f.plots.set_follow(false);
  f.plots.append_many(square().telemetry);
  f.plots.set_events({{0.0, "start"}, {40.0, "estop"}, {40.0, "ended"}, {40.4, "link lost"}, {75.0, "x"}});
  f.plots.replot_now();
  for (const char* which : {"velocity", "errors"}) {
    const auto boxes = event_label_boxes(f.plots.plot(which));
    ASSERT_EQ(boxes.size(), 5u) << which;
    for (auto a = boxes.begin(); a != boxes.end(); ++a) {
      for (auto b = std::next(a); b != boxes.end(); ++b)
        EXPECT_FALSE(a->second.intersects(b->second))
            << which << ": '" << a->first.toStdString() << "' and '" << b->first.toStdString() << "' overlap";
      // Inside the plot's top rect, left edge at the event's time.
      EXPECT_TRUE(f.rect(which)->rect().contains(a->second.toRect()))
          << which << " " << a->first.toStdString();
    }
    // The same time: one under the other, the first above; labels with room stay in the top row.
    EXPECT_DOUBLE_EQ(boxes.at("estop").left(), boxes.at("ended").left());
    EXPECT_LT(boxes.at("estop").top(), boxes.at("ended").top());
    EXPECT_DOUBLE_EQ(boxes.at("start").top(), boxes.at("estop").top());
    EXPECT_DOUBLE_EQ(boxes.at("x").top(), boxes.at("estop").top());
  }
  // Zoomed in far enough, the nearby "link lost" has room beside "estop" again: the rows follow the zoom.
  QCustomPlot* v = f.plots.plot("velocity");
  v->axisRect(0)->axis(QCPAxis::atBottom)->setRange(39.0, 42.0);  // as a wheel zoom does
  f.plots.replot_now();
  const auto zoomed = event_label_boxes(v);
  EXPECT_DOUBLE_EQ(zoomed.at("link lost").top(), zoomed.at("estop").top());
  EXPECT_FALSE(zoomed.at("link lost").intersects(zoomed.at("ended")));

  // A picture to look at: TS_UI_PLOTS_EVENTS_PNG=path keeps it.
  const QString out = qEnvironmentVariable("TS_UI_PLOTS_EVENTS_PNG");
  if (!out.isEmpty()) {
    v->axisRect(0)->axis(QCPAxis::atBottom)->setRange(0.0, 80.0);
    f.plots.replot_now();
    ASSERT_TRUE(f.plots.grab().toImage().save(out));
  }
}

TEST(LivePlots, ClearDropsTelemetryAndKeepsTheReferenceAndEvents) {
  Fixture f;
  f.plots.append_many(square().telemetry);
  f.plots.set_cursor_time(12.0);
  f.plots.set_events({{30.0, "fault"}});
  f.plots.replot_now();
  f.plots.clear();  // as a replay's seek does before refilling
  f.plots.replot_now();
  int fault_labels = 0;
  for (int i = 0; i < f.plots.plot("errors")->itemCount(); ++i) {
    auto* text = qobject_cast<QCPItemText*>(f.plots.plot("errors")->item(i));
    if (text != nullptr && text->text() == "fault") ++fault_labels;
  }
  EXPECT_EQ(fault_labels, 1);
  EXPECT_EQ(f.plots.buffer().size(), 0u);
  EXPECT_TRUE(std::isnan(f.plots.cursor_time()));
  EXPECT_TRUE(curve_named(f.plots.plot("xy"), "robot")->data()->isEmpty());
  EXPECT_GT(curve_named(f.plots.plot("xy"), "reference")->data()->size(), 3);
  EXPECT_TRUE(graph_named(f.plots.plot("velocity"), "commanded")->data()->isEmpty());
  EXPECT_FALSE(graph_named(f.plots.plot("velocity"), "reference")->data()->isEmpty());
}

TEST(LivePlots, WithoutATrajectoryTheReferencePathComesFromTelemetry) {
  LivePlots plots;
  plots.resize(1200, 700);
  plots.append_many(square().telemetry);
  plots.replot_now();
  bool found = false;
  const QCPRange rx = curve_named(plots.plot("xy"), "reference")->getKeyRange(found);
  ASSERT_TRUE(found);
  EXPECT_NEAR(rx.lower, 0.0, 1e-3);
  EXPECT_NEAR(rx.upper, 2.0, 1e-3);
}

TEST(LivePlots, ExportWritesPngAndSvgAndRefusesBadNames) {
  Fixture f;
  f.plots.append_many(square().telemetry);
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  QString error;
  for (const char* which : {"xy", "velocity", "errors"}) {
    const QString png = dir.filePath(QString(which) + ".png");
    const QString svg = dir.filePath(QString(which) + ".svg");
    ASSERT_TRUE(f.plots.export_plot(which, png, &error)) << error.toStdString();
    ASSERT_TRUE(f.plots.export_plot(which, svg, &error)) << error.toStdString();
    QFile p(png), s(svg);
    ASSERT_TRUE(p.open(QIODevice::ReadOnly));
    ASSERT_TRUE(s.open(QIODevice::ReadOnly));
    const QByteArray pb = p.readAll(), sb = s.readAll();
    EXPECT_GT(pb.size(), 5000);
    EXPECT_TRUE(pb.startsWith("\x89PNG"));
    EXPECT_TRUE(sb.contains("<svg"));
    EXPECT_TRUE(sb.contains("<path") || sb.contains("<polyline"));
  }
  EXPECT_FALSE(f.plots.export_plot("xy", dir.filePath("xy.jpg"), &error));
  EXPECT_TRUE(error.contains("xy.jpg")) << error.toStdString();
  EXPECT_FALSE(f.plots.export_plot("speed", dir.filePath("a.png"), &error));
  EXPECT_TRUE(error.contains("speed"));
  EXPECT_FALSE(f.plots.export_plot("xy", dir.filePath("missing/dir/xy.png"), &error));
  EXPECT_TRUE(error.contains("missing/dir/xy.png")) << error.toStdString();
}

// A picture of the widget with a run, events and the cursor: set TS_UI_PLOTS_PNG=path to keep it
// (that is how the screenshot in docs/ was checked by eye).
TEST(LivePlots, RendersASquareRun) {
  Fixture f;
  f.plots.set_follow(false);
  f.plots.append_many(square().telemetry);
  f.plots.set_events({{0.0, "start"}, {80.0, "finished"}});
  f.plots.set_cursor_time(47.5);
  f.plots.replot_now();
  const QImage image = f.plots.grab().toImage();
  ASSERT_FALSE(image.isNull());
  EXPECT_EQ(image.width(), 1400);
  const QString out = qEnvironmentVariable("TS_UI_PLOTS_PNG");
  if (!out.isEmpty()) {
    ASSERT_TRUE(image.save(out));
  }
  // The same on a dark palette: the plots take their background and text from it.
  QPalette dark;
  dark.setColor(QPalette::Window, QColor(40, 42, 46));
  dark.setColor(QPalette::Base, QColor(30, 31, 34));
  dark.setColor(QPalette::Text, QColor(220, 220, 220));
  dark.setColor(QPalette::WindowText, QColor(220, 220, 220));
  dark.setColor(QPalette::Button, QColor(50, 52, 56));
  dark.setColor(QPalette::ButtonText, QColor(220, 220, 220));
  f.plots.setPalette(dark);
  f.plots.replot_now();
  const QImage dark_image = f.plots.grab().toImage();
  const QPoint corner = f.rect("xy")->topLeft() + QPoint(3, 3);
  const QPoint in_xy = f.plots.plot("xy")->mapTo(&f.plots, corner);
  EXPECT_LT(QColor(dark_image.pixel(in_xy)).lightness(), 80);  // the plot's background went dark
  EXPECT_GT(QColor(image.pixel(in_xy)).lightness(), 200);
  const QString dark_out = qEnvironmentVariable("TS_UI_PLOTS_DARK_PNG");
  if (!dark_out.isEmpty()) {
    ASSERT_TRUE(dark_image.save(dark_out));
  }
}

/// Every legend item and the title of `plot` are laid out at least at their minimum size and lie
/// inside the plot (nothing is clipped such as "refere" for "reference").
void expect_header_shown_in_full(QCustomPlot* plot, const char* which) {
  const QRect viewport = plot->viewport();
  int items = 0;
  for (QCPLayoutElement* e : plot->plotLayout()->elements(true)) {
    if (e == nullptr) continue;
    const bool is_item = qobject_cast<QCPAbstractLegendItem*>(e) != nullptr;
    const bool is_title = qobject_cast<QCPTextElement*>(e) != nullptr;
    if (!is_item && !is_title) continue;
    items += is_item ? 1 : 0;
    EXPECT_GE(e->outerRect().width(), e->minimumOuterSizeHint().width()) << which;
    EXPECT_TRUE(viewport.contains(e->outerRect())) << which;
    for (int r = 0; r < plot->axisRectCount(); ++r)
      EXPECT_FALSE(e->outerRect().intersects(plot->axisRect(r)->rect())) << which << " covers rect " << r;
  }
  EXPECT_GT(items, 0) << which;
}

TEST(LivePlots, LegendsAndTitlesShowInFullAtNarrowAndWideSizes) {
  Fixture f;
  f.plots.append_many(square().telemetry);
  // 700 px: the plots area of the main window on a 1366 x 768 screen; 1400: on 1920 x 1080.
  for (const int width_px : {700, 1000, 1400}) {
    f.plots.resize(width_px, 560);
    QTest::qWait(1);
    f.plots.replot_now();
    for (const char* which : {"xy", "velocity", "errors"}) {
      SCOPED_TRACE(width_px);
      expect_header_shown_in_full(f.plots.plot(which), which);
    }
  }
}

// Laps over the same square are not drawn again where the path already covers the pixels: twenty
// minutes of laps cost a few laps' worth of points, and the last lap is still drawn to its end.
TEST(LivePlots, RepeatedLapsDoNotGrowTheDrawnPath) {
  Fixture f;
  f.plots.set_follow(false);
  f.plots.append_many(square().telemetry);
  f.plots.replot_now();
  QCPCurve* robot = curve_named(f.plots.plot("xy"), "robot");
  const int one_lap = robot->data()->size();
  f.plots.clear();
  const auto laps = testing::long_run(square(), 1200.0);  // 15 laps
  f.plots.append_many(laps);
  f.plots.set_cursor_time(1195.0);
  f.plots.replot_now();
  const int many = robot->data()->size();
  EXPECT_GT(many, one_lap);
  EXPECT_LT(many, 4 * one_lap);
  // Every sample lies within a pixel of a drawn point (nothing of the path is lost).
  QCPAxisRect* r = f.rect("xy");
  const double m_per_px = r->axis(QCPAxis::atBottom)->range().size() / r->width();
  std::vector<QPointF> drawn;
  for (auto it = robot->data()->constBegin(); it != robot->data()->constEnd(); ++it) {
    if (std::isfinite(it->key)) drawn.emplace_back(it->key, it->value);
  }
  for (std::size_t i = 0; i < laps.size(); i += 97) {
    double best = 1e9;
    for (const QPointF& p : drawn)
      best = std::min(best, std::hypot(p.x() - laps[i].x_m, p.y() - laps[i].y_m));
    ASSERT_LT(best, 1.5 * m_per_px) << "sample " << i;
  }
  const QString out = qEnvironmentVariable("TS_UI_PLOTS_LAPS_PNG");
  if (!out.isEmpty()) {
    ASSERT_TRUE(f.plots.grab().save(out));
  }
}

}  // namespace
}  // namespace ts::ui
