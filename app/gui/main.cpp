// FaceTransfer desktop app.
// Usage: FaceTransfer [--autosave-interval-ms N] [--recover] [project.ftproj]
#include "main_window.h"

#include <QApplication>
#include <QIcon>
#include <QSurfaceFormat>
#include <QVTKOpenGLNativeWidget.h>
#include <cstdio>

int main(int argc, char** argv) {
  // Must precede QApplication, or VTK gets a context it cannot use.
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  QApplication::setOrganizationName(QStringLiteral("FaceTransfer"));
  QApplication::setApplicationName(QStringLiteral("FaceTransfer"));
  QApplication::setApplicationVersion(QStringLiteral(FACETRANSFER_VERSION));
  // Lets the desktop match the window to its .desktop entry (and icon).
  QApplication::setDesktopFileName(QStringLiteral(FACETRANSFER_APP_ID));
  // The installed theme icon when there is one, the compiled-in SVG otherwise.
  QApplication::setWindowIcon(QIcon::fromTheme(QStringLiteral(FACETRANSFER_APP_ID),
                                               QIcon(QStringLiteral(":/icons/facetransfer.svg"))));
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
