// FaceTransfer desktop app.
// Usage: FaceTransfer [--autosave-interval-ms N] [--recover] [project.ftproj]
#include "main_window.h"

#include <QApplication>
#include <QSurfaceFormat>
#include <QVTKOpenGLNativeWidget.h>
#include <cstdio>

int main(int argc, char** argv) {
  // Must precede QApplication, or VTK gets a context it cannot use.
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  QApplication::setOrganizationName(QStringLiteral("FaceTransfer"));
  QApplication::setApplicationName(QStringLiteral("FaceTransfer"));
  const ftgui::StartupOptions options = ftgui::parseStartupOptions(QApplication::arguments());
  if (!options.error.isEmpty()) {
    std::fprintf(stderr, "FaceTransfer: %s\n", qPrintable(options.error));
    return 2;
  }
  ftgui::MainWindow w;
  w.show();
  w.start(options);
  return app.exec();
}
