// ts_render_icon: renders an SVG to a square PNG with Qt's SVG renderer (the hicolor icon sizes of
// the desktop entry are rendered from the one drawn SVG at build time, so they cannot drift).
// Usage: ts_render_icon IN.svg SIZE OUT.png

#include <cstdio>
#include <cstdlib>

#include <QImage>
#include <QPainter>
#include <QString>
#include <QSvgRenderer>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: ts_render_icon IN.svg SIZE OUT.png\n");
    return 2;
  }
  const QString in = QString::fromLocal8Bit(argv[1]);
  bool ok = false;
  const int size = QString::fromLocal8Bit(argv[2]).toInt(&ok);
  if (!ok || size < 1 || size > 4096) {
    std::fprintf(stderr, "ts_render_icon: SIZE: expected 1..4096 pixels, got '%s'\n", argv[2]);
    return 2;
  }
  QSvgRenderer renderer(in);
  if (!renderer.isValid()) {
    std::fprintf(stderr, "ts_render_icon: %s: not a valid SVG\n", argv[1]);
    return 1;
  }
  QImage image(size, size, QImage::Format_ARGB32_Premultiplied);
  image.fill(Qt::transparent);
  {
    QPainter painter(&image);
    painter.setRenderHint(QPainter::Antialiasing);
    renderer.render(&painter);
  }
  if (!image.save(QString::fromLocal8Bit(argv[3]), "PNG")) {
    std::fprintf(stderr, "ts_render_icon: %s: cannot write\n", argv[3]);
    return 1;
  }
  return 0;
}
