// FaceTransfer desktop app. Usage: FaceTransfer [project.ftproj]
#include "main_window.h"

#include <QApplication>
#include <QIcon>
#include <QSurfaceFormat>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>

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
  ftgui::MainWindow w;
  w.show();
  const QStringList args = QApplication::arguments();
  if (args.size() > 1) w.openProject(args[1]);
  QTimer::singleShot(0, &w, [&w] { w.checkForRecovery(); });
  return app.exec();
}
