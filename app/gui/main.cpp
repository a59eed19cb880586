// FaceTransfer desktop app. Usage: FaceTransfer [project.ftproj]
#include "main_window.h"

#include <QApplication>
#include <QSurfaceFormat>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>

int main(int argc, char** argv) {
  // Must precede QApplication, or VTK gets a context it cannot use.
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  QApplication::setOrganizationName(QStringLiteral("FaceTransfer"));
  QApplication::setApplicationName(QStringLiteral("FaceTransfer"));
  ftgui::MainWindow w;
  w.show();
  const QStringList args = QApplication::arguments();
  if (args.size() > 1) w.openProject(args[1]);
  QTimer::singleShot(0, &w, [&w] { w.checkForRecovery(); });
  return app.exec();
}
