// Builds the real window on a project, optionally computes the setup and
// shows regions / a pose / a timeline time, then captures the X screen with
// ImageMagick's `import`. Run under xvfb-run; used for resources/screenshots.
// Usage: ft_gui_screenshot project out.png [--regions] [--pose N --weight W]
//        [--time T] [--pick-target P] [--truth DIR --heatmap]
//        [--preset front|side|top] [--hover-target P] [--livelink CSV]
//        [--obj-sequence DIR] [--animation-clip START] [--select-key COLUMN:KEY]
#include "landmark_panel.h"
#include "main_window.h"
#include "timeline_widget.h"

#include <QApplication>
#include <QMouseEvent>
#include <QProcess>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>
#include <iostream>

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QStandardPaths::setTestModeEnabled(true);
  QApplication app(argc, argv);
  const QStringList a = QApplication::arguments();
  if (a.size() < 3) {
    std::cerr << "usage: ft_gui_screenshot project out.png [options]\n";
    return 2;
  }
  ftgui::MainWindow w;
  w.setPromptsEnabled(false);
  w.setGeometry(0, 0, 1600, 900);
  w.show();
  if (!w.openProject(a[1])) return 1;
  auto opt = [&](const QString& name) { const int i = a.indexOf(name); return i > 0 && i + 1 < a.size() ? a[i + 1] : QString(); };
  if (a.contains("--regions") || a.contains("--heatmap") || !opt("--pose").isEmpty() || !opt("--time").isEmpty()) {
    if (!w.computeSetupBlocking()) return 1;
  }
  if (a.contains("--regions")) w.setShowRegions(true);
  if (!opt("--truth").isEmpty() && !w.loadGroundTruth(opt("--truth"))) return 1;
  if (!opt("--clips").isEmpty()) {
    // "--clips i:s:e,i:s:e" adds pose i from s to e seconds.
    for (const QString& c : opt("--clips").split(',')) {
      const QStringList f = c.split(':');
      w.addClip(QString::fromStdString(w.project()->poseNames()[size_t(f[0].toInt())]), f[1].toDouble(), f[2].toDouble());
    }
  }
  if (!opt("--livelink").isEmpty() && !w.importLiveLink(opt("--livelink"))) return 1;
  if (!opt("--obj-sequence").isEmpty() && !w.importObjSequence(opt("--obj-sequence"))) return 1;
  if (!opt("--animation-clip").isEmpty()) {
    // The last animation of the base (the one just imported) as one clip.
    w.addAnimationClip(int(w.project()->animations().size()) - 1, opt("--animation-clip").toDouble());
    if (!opt("--select-key").isEmpty()) {
      const QStringList k = opt("--select-key").split(':');
      w.selectClipKey(k[0].toInt(), k[1].toInt());
    }
  }
  if (!opt("--pose").isEmpty()) {
    w.selectPose(opt("--pose").toInt());
    w.setPoseWeight(opt("--weight").isEmpty() ? 1.0 : opt("--weight").toDouble());
  }
  if (!opt("--time").isEmpty()) w.setTime(opt("--time").toDouble());
  if (a.contains("--heatmap")) w.setShowErrorHeatmap(true);
  if (!opt("--pick-target").isEmpty()) {
    w.landmarkPanel()->setModel(ftgui::Model::Target);
    const int p = opt("--pick-target").toInt();
    w.project()->setPoint(ftgui::Model::Target, p, -1);
    w.landmarkPanel()->setCurrent(p);
  }
  if (!opt("--preset").isEmpty()) {
    const QString p = opt("--preset");
    w.view(ftgui::Model::Base)->setPreset(p == "side"  ? ftgui::MeshView::Preset::Side
                                          : p == "top" ? ftgui::MeshView::Preset::Top
                                                       : ftgui::MeshView::Preset::Front);
    w.setCamerasLinked(true);
  }
  if (!opt("--hover-target").isEmpty()) {
    // A mouse move over the target vertex of point P, as the pointer would
    // make it: the app picks, highlights and fills the status bar itself.
    QTimer::singleShot(800, &app, [&] {
      const int v = w.project()->points(ftgui::Model::Target)[size_t(opt("--hover-target").toInt())];
      ftgui::MeshView* tv = w.view(ftgui::Model::Target);
      const QPoint at = tv->projectToWidget(w.project()->target()->positions[size_t(v)]).toPoint();
      QMouseEvent move(QEvent::MouseMove, at, tv->mapToGlobal(at), Qt::NoButton, Qt::NoButton, Qt::NoModifier);
      QApplication::sendEvent(tv, &move);
    });
  }
  QTimer::singleShot(2500, &app, [&] {
    const int rc = QProcess::execute(QStringLiteral("import"), {QStringLiteral("-window"), QStringLiteral("root"), a[2]});
    w.project()->setModified(false);
    QApplication::exit(rc);
  });
  return app.exec();
}
