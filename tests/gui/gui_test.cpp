// End-to-end tests of the desktop app, run under Xvfb (see CMakeLists.txt):
// load, pick (API and a simulated click), undo, setup, timeline, export,
// project round trip, autosave recovery and one rendering baseline.
#include "commands.h"
#include "data_dir.h"
#include "export.h"
#include "gui_test_support.h"
#include "landmark_panel.h"
#include "main_window.h"
#include "mesh_view.h"
#include "timeline_widget.h"

#include "facetransfer/base_model.h"
#include "facetransfer/eval.h"
#include "facetransfer/gltf_io.h"
#include "facetransfer/io.h"
#include "facetransfer/landmarks.h"
#include "facetransfer/point_cache.h"

#include <QElapsedTimer>
#include <QProcess>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>
#include <QtTest>
#include <nlohmann/json.hpp>
#include <QAction>
#include <QLabel>
#include <QStatusBar>
#include <QComboBox>
#include <QFileDialog>
#include <QLineEdit>
#include <QMenu>
#include <QMessageBox>
#include <QProgressDialog>
#include <QPushButton>
#include <QSettings>
#include <QDoubleSpinBox>
#include <QListWidget>
#include <QSemaphore>
#include <QSignalSpy>
#include <QSpinBox>
#include <QTextStream>
#include <vtkActor2DCollection.h>
#include <vtkCallbackCommand.h>
#include <vtkRenderWindow.h>
#include <vtkCamera.h>
#include <vtkDataArray.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <functional>
#include <memory>

#include <cstdio>

using namespace ftgui;

class GuiTest : public QObject {
  Q_OBJECT
private slots:
  void initTestCase();
  void openModels();
  void placeLandmarksThroughPanel();
  void placeLandmarkByClick();
  void undoRedoLandmark();
  void landmarkWarningsCatchSwaps();
  void computeSetup();
  void hoverHighlightsMatchedBaseVertex();
  void hoverIsThrottled();
  void viewsRenderOneAtATime();
  void dragLandmarkIsOneUndoableStep();
  void hiddenGlyphIsNotGrabbed();
  void overlappingClipsAdd();
  void timelineDragIsUndoable();
  void liveLinkTakeAsOneClip();
  void objSequenceAsOneClip();
  void gltfAnimationAsOneClip();
  void exportGlbAndObjSequence();
  void exportDialogAsksBeforeOverwriting();
  void exportDialogShowsProgressAndCancels();
  void exportDialogFilesReadBackByCli();
  void recentFilesMenu();
  void unsavedChangesPrompt();
  void projectRoundTrip();
  void openingReadsOnAWorker();
  void autosaveRecovery();
  void autosaveSurvivesKill9();
  void sideBySideImage();
  void aboutShowsVersion();
  void demoProjectFromBuildTree();
  void narrowEyesReportTheLidScale();
  void errorHeatmapMatchesEval();
  void errorHeatmapWithoutMask();
  void cleanupTestCase();

private:
  ftgui_test::DataSet data_;
  MainWindow* w_ = nullptr;
  QTemporaryDir tmp_;
  PointArray basePts_, targetPts_;
};

void GuiTest::initTestCase() {
  QVERIFY(tmp_.isValid());
  data_ = ftgui_test::findData();
  qInfo("data set: %s", qPrintable(data_.name));
  w_ = new MainWindow;
  w_->setPromptsEnabled(false);
  w_->resize(1200, 760);
  w_->show();
  QVERIFY(QTest::qWaitForWindowExposed(w_));
}

void GuiTest::openModels() {
  QVERIFY(w_->openBase(data_.baseMesh, data_.shapes));
  QVERIFY(w_->openTarget(data_.targetMesh));
  QVERIFY(w_->project()->base()->poses.size() > 2);
  QVERIFY(w_->view(Model::Base)->hasMesh());
  // A broken file is reported, not thrown through the event loop.
  QVERIFY(!w_->openTarget(tmp_.filePath("missing.obj")));
  basePts_ = toPoints(ft::readLandmarks(data_.baseLandmarks.toStdString(), w_->project()->base()->neutral));
  targetPts_ = toPoints(ft::readLandmarks(data_.targetLandmarks.toStdString(), *w_->project()->target()));
}

void GuiTest::placeLandmarksThroughPanel() {
  LandmarkPanel* lp = w_->landmarkPanel();
  lp->setModel(Model::Base);
  lp->setCurrent(0);
  for (int p = 0; p < kPointCount; ++p) {
    QCOMPARE(lp->current(), p);  // placing advances to the next missing point
    lp->place(basePts_[p]);
  }
  QCOMPARE(w_->project()->points(Model::Base), basePts_);
  lp->setModel(Model::Target);
  lp->setCurrent(0);
  for (int p = 0; p < kPointCount; ++p) {
    lp->setCurrent(p);
    lp->place(targetPts_[p]);
  }
  QCOMPARE(w_->project()->points(Model::Target), targetPts_);
  QVERIFY(w_->project()->landmarksComplete(Model::Base));
  QVERIFY(lp->warnings().isEmpty());
}

void GuiTest::placeLandmarkByClick() {
  // Click where the target's nose tip projects; the picked vertex must be it
  // or a close neighbour.
  const int point = 2 + ft::lm::NoseTip;
  LandmarkPanel* lp = w_->landmarkPanel();
  lp->setModel(Model::Target);
  lp->setCurrent(point);
  lp->clearCurrent();
  QCOMPARE(w_->project()->points(Model::Target)[point], -1);
  MeshView* v = w_->view(Model::Target);
  v->setPreset(MeshView::Preset::Front);
  v->render();
  const ft::Mesh& mesh = *w_->project()->target();
  const ft::Vec3 x = mesh.positions[size_t(targetPts_[point])];
  vtkRenderer* r = v->renderer();
  r->SetWorldPoint(x.x(), x.y(), x.z(), 1.0);
  r->WorldToDisplay();
  double d[3];
  r->GetDisplayPoint(d);
  const double dpr = v->devicePixelRatioF();
  const QPoint pos(int(std::lround(d[0] / dpr)), int(std::lround(v->height() - 1 - d[1] / dpr)));
  QTest::mouseClick(v, Qt::LeftButton, Qt::NoModifier, pos);
  const int picked = w_->project()->points(Model::Target)[point];
  QVERIFY2(picked >= 0, "the click placed no landmark");
  const double dist = (mesh.positions[size_t(picked)] - x).norm();
  QVERIFY2(dist < 0.02 * ft::boundingDiagonal(mesh.positions), qPrintable(QString::number(dist)));
  // Put back the reference vertex for the setup below.
  lp->setCurrent(point);
  lp->place(targetPts_[point]);
}

void GuiTest::landmarkWarningsCatchSwaps() {
  const ft::Points& pos = w_->project()->base()->neutral.positions;
  QVERIFY(landmarkWarnings(basePts_, pos).isEmpty());
  PointArray lids = basePts_;
  std::swap(lids[2 + ft::lm::UpperRightEyelid], lids[2 + ft::lm::LowerRightEyelid]);
  const QStringList w = landmarkWarnings(lids, pos);
  QCOMPARE(w.size(), 1);
  QVERIFY2(w[0].contains(QStringLiteral("swapped")), qPrintable(w[0]));
  PointArray sides = basePts_;
  std::swap(sides[2 + ft::lm::RightCheek], sides[2 + ft::lm::LeftCheek]);
  QCOMPARE(landmarkWarnings(sides, pos).size(), 2);  // each cheek on the wrong side
}

void GuiTest::undoRedoLandmark() {
  Project* pr = w_->project();
  const int before = pr->points(Model::Base)[5];
  const int other = basePts_[9];
  pr->undoStack()->push(new SetPointCommand(pr, Model::Base, 5, other));
  QCOMPARE(pr->points(Model::Base)[5], other);
  // Point 5 now shares its vertex with point 9: the base's warnings say so.
  QVERIFY(landmarkWarnings(pr->points(Model::Base), pr->base()->neutral.positions)
              .join(' ').contains(QStringLiteral("same vertex")));
  pr->undoStack()->undo();
  QCOMPARE(pr->points(Model::Base)[5], before);
  pr->undoStack()->redo();
  QCOMPARE(pr->points(Model::Base)[5], other);
  pr->undoStack()->undo();
  QCOMPARE(pr->points(Model::Base), basePts_);
}

void GuiTest::computeSetup() {
  QVERIFY(w_->computeSetupBlocking());
  const Project* pr = w_->project();
  QCOMPARE(pr->transferredPoses().size(), pr->base()->poses.size());
  QCOMPARE(pr->setup()->targetRegions().label.size(), pr->target()->vertexCount());
  // Previewing a pose moves the target off its neutral.
  w_->selectPose(0);
  w_->setPoseWeight(1.0);
  double moved = 0;
  const auto& now = w_->view(Model::Target)->positions();
  for (size_t i = 0; i < now.size(); ++i) moved = std::max(moved, (now[i] - pr->target()->positions[i]).norm());
  QVERIFY(moved > 0);
}

namespace {

QPoint widgetPos(MeshView* v, const ft::Vec3& x) { return v->projectToWidget(x).toPoint(); }

// The app's answer, recomputed from the setup: the corner of the matched
// base triangle with the largest barycentric weight.
int expectedBaseVertex(const ft::TransferSetup& s, int targetVertex) {
  const auto& w = s.correspondence().weight[size_t(targetVertex)];
  int best = 0;
  for (int k = 1; k < 3; ++k)
    if (w[size_t(k)] > w[size_t(best)]) best = k;
  return s.correspondence().vertex[size_t(targetVertex)][size_t(best)];
}

QString statusText(MainWindow& m, const char* name) {
  auto* label = m.statusBar()->findChild<QLabel*>(QString::fromLatin1(name));
  return label ? label->text() : QStringLiteral("<no %1 label>").arg(name);
}

}  // namespace

void GuiTest::hoverHighlightsMatchedBaseVertex() {
  // Real pointer moves (QTest::mouseMove warps the X pointer) over the
  // target view; the base view must mark the matched base vertex.
  const Project& pr = *w_->project();
  QVERIFY(pr.setup() && pr.setup()->correspondence().size() == pr.target()->vertexCount());
  w_->selectPose(-1);
  w_->setTime(0);
  MeshView* tv = w_->view(Model::Target);
  MeshView* bv = w_->view(Model::Base);
  bv->setPreset(MeshView::Preset::Front);
  w_->setCamerasLinked(true);
  tv->render();
  const ft::Points& tpos = pr.target()->positions;
  const ft::Points& bpos = pr.base()->neutral.positions;
  const double tdiag = ft::boundingDiagonal(tpos), bdiag = ft::boundingDiagonal(bpos);
  for (const int point : {2 + ft::lm::NoseTip, 2 /* outer_right_eyebrow */, 2 + ft::lm::LowerLip}) {
    const ft::Vec3 x = tpos[size_t(targetPts_[point])];
    QTest::mouseMove(tv, widgetPos(tv, x));
    QTRY_VERIFY_WITH_TIMEOUT(w_->hoveredTargetVertex() >= 0 &&
                                 (tpos[size_t(w_->hoveredTargetVertex())] - x).norm() < 0.02 * tdiag, 5000);
    const int t = w_->hoveredTargetVertex();
    QCOMPARE(tv->highlight(), t);
    const int b = expectedBaseVertex(*pr.setup(), t);
    QCOMPARE(w_->highlightedBaseVertex(), b);
    QCOMPARE(bv->highlight(), b);
    // Landmarks match landmarks: the base vertex is near the same landmark on the base.
    const double d = (bpos[size_t(b)] - bpos[size_t(basePts_[point])]).norm();
    QVERIFY2(d < 0.03 * bdiag, qPrintable(QString("%1: base vertex %2 is %3 from the landmark")
                                              .arg(pointName(point)).arg(b).arg(d / bdiag)));
    const QString status = statusText(*w_, "hoverStatus");
    QVERIFY2(status.contains(QStringLiteral("vertex %1 ").arg(t)) &&
                 status.contains(QStringLiteral("base vertex %1 ").arg(b)),
             qPrintable(status));
  }
  // Off the model (a corner of the view): no highlight, no status.
  QTest::mouseMove(tv, QPoint(3, 3));
  QTRY_COMPARE_WITH_TIMEOUT(w_->hoveredTargetVertex(), -1, 5000);
  QCOMPARE(bv->highlight(), -1);
  QCOMPARE(tv->highlight(), -1);
  QVERIFY(statusText(*w_, "hoverStatus").isEmpty());
}

void GuiTest::hoverIsThrottled() {
  // A burst of moves before the event loop runs: at most one pick and one
  // new highlight, and the base view is rendered at most once for it.
  MeshView* tv = w_->view(Model::Target);
  MeshView* bv = w_->view(Model::Base);
  const ft::Points& tpos = w_->project()->target()->positions;
  const QPoint a = widgetPos(tv, tpos[size_t(targetPts_[2 + ft::lm::LeftCheek])]);
  const QPoint b = widgetPos(tv, tpos[size_t(targetPts_[2 + ft::lm::RightCheek])]);
  // Let what the previous test left behind (a hover timer, the highlight's
  // clearing render) finish first: only this burst's renders may count.
  QTest::qWait(3 * MeshView::kHoverIntervalMs);
  QTRY_VERIFY_WITH_TIMEOUT(!bv->renderPending() && !tv->renderPending(), 2000);
  QSignalSpy hovered(tv, &MeshView::vertexHovered);
  int baseRenders = 0;
  auto cb = vtkSmartPointer<vtkCallbackCommand>::New();
  cb->SetClientData(&baseRenders);
  cb->SetCallback([](vtkObject*, unsigned long, void* n, void*) { ++*static_cast<int*>(n); });
  const unsigned long tag = bv->renderWindow()->AddObserver(vtkCommand::EndEvent, cb);
  for (int k = 0; k <= 40; ++k) {
    const QPoint p = a + (b - a) * k / 40;
    QMouseEvent move(QEvent::MouseMove, p, tv->mapToGlobal(p), Qt::NoButton, Qt::NoButton, Qt::NoModifier);
    QApplication::sendEvent(tv, &move);
  }
  QCOMPARE(hovered.count(), 0);  // nothing picked while the moves pour in
  QTRY_COMPARE_WITH_TIMEOUT(hovered.count(), 1, 2000);
  QTest::qWait(3 * MeshView::kHoverIntervalMs);
  QCOMPARE(hovered.count(), 1);
  bv->renderWindow()->RemoveObserver(tag);
  QVERIFY2(baseRenders <= 1, qPrintable(QString("%1 base renders for one hover").arg(baseRenders)));
  // The pick was at the last position of the burst.
  QCOMPARE(hovered.first().first().toInt(), tv->pickVertex(b));
  QCOMPARE(w_->highlightedBaseVertex(), expectedBaseVertex(*w_->project()->setup(), tv->pickVertex(b)));
  const QPoint off(3, 3);
  QMouseEvent leave(QEvent::MouseMove, off, tv->mapToGlobal(off), Qt::NoButton, Qt::NoButton, Qt::NoModifier);
  QApplication::sendEvent(tv, &leave);
  QTRY_COMPARE_WITH_TIMEOUT(w_->hoveredTargetVertex(), -1, 5000);
}

void GuiTest::viewsRenderOneAtATime() {
  MeshView a, b;
  const int visibleBefore = a.renderer()->VisibleActorCount();  // the title
  for (MeshView* v : {&a, &b}) {
    v->resize(240, 200);
    v->show();
    QVERIFY(QTest::qWaitForWindowExposed(v));
  }
  // Their start-up warm-up renders (shader compilation) leave them empty.
  QTest::qWait(100);
  QCOMPARE(a.polyData()->GetNumberOfPoints(), vtkIdType(0));
  QCOMPARE(a.renderer()->VisibleActorCount(), visibleBefore);
  // A timer that falls due while the first view renders runs before the
  // second view's render: the UI answers between two long renders.
  a.requestRender();
  b.requestRender();
  QVERIFY(a.renderPending() && b.renderPending());
  bool aPending = true, bPending = false, fired = false;
  QTimer beat;  // an object, not QTimer::singleShot(0): that is a posted event
  beat.setSingleShot(true);
  connect(&beat, &QTimer::timeout, this, [&] {
    fired = true;
    aPending = a.renderPending();
    bPending = b.renderPending();
  });
  beat.start(0);
  QTRY_VERIFY(fired);
  QVERIFY(!aPending);
  QVERIFY(bPending);
  QTRY_VERIFY(!b.renderPending());
}

void GuiTest::dragLandmarkIsOneUndoableStep() {
  Project* pr = w_->project();
  MeshView* tv = w_->view(Model::Target);
  tv->setPreset(MeshView::Preset::Front);
  tv->render();
  const ft::Points& tpos = pr->target()->positions;
  const int point = 2 + ft::lm::NoseTip;
  const int from = pr->points(Model::Target)[point];
  const ft::Vec3 nose = tpos[size_t(from)], cheek = tpos[size_t(targetPts_[2 + ft::lm::RightCheek])];
  const QPoint start = widgetPos(tv, nose), end = widgetPos(tv, 0.5 * (nose + cheek));
  QCOMPARE(tv->glyphAt(start), point);
  const int expected = tv->pickVertex(end);
  QVERIFY(expected >= 0 && expected != from);
  vtkCamera* cam = tv->renderer()->GetActiveCamera();
  ft::Vec3 eyeBefore, eyeAfter;
  cam->GetPosition(eyeBefore.data());
  const int steps = pr->undoStack()->index();
  QTest::mousePress(tv, Qt::LeftButton, Qt::NoModifier, start);
  QCOMPARE(tv->draggedPoint(), point);
  for (int k = 1; k <= 10; ++k) {
    const QPoint p = start + (end - start) * k / 10;
    QMouseEvent move(QEvent::MouseMove, p, tv->mapToGlobal(p), Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(tv, &move);
  }
  // While dragging the document is untouched; only the release edits it.
  QCOMPARE(pr->points(Model::Target)[point], from);
  QTest::mouseRelease(tv, Qt::LeftButton, Qt::NoModifier, end);
  QCOMPARE(tv->draggedPoint(), -1);
  QCOMPARE(pr->points(Model::Target)[point], expected);
  QCOMPARE(pr->undoStack()->index(), steps + 1);
  QCOMPARE(pr->undoStack()->undoText(), QStringLiteral("Move %1").arg(pointName(point)));
  // The press went to the glyph, not to the camera.
  cam->GetPosition(eyeAfter.data());
  QCOMPARE((eyeAfter - eyeBefore).norm(), 0.0);
  pr->undoStack()->undo();
  QCOMPARE(pr->points(Model::Target)[point], from);
  pr->undoStack()->redo();
  QCOMPARE(pr->points(Model::Target)[point], expected);
  pr->undoStack()->undo();
  QCOMPARE(pr->points(Model::Target), targetPts_);
  // Off the surface the glyph stays on the last vertex it snapped to.
  const QPoint outside(3, 3);
  QTest::mousePress(tv, Qt::LeftButton, Qt::NoModifier, start);
  QMouseEvent move(QEvent::MouseMove, outside, tv->mapToGlobal(outside), Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(tv, &move);
  QTest::mouseRelease(tv, Qt::LeftButton, Qt::NoModifier, outside);
  QCOMPARE(pr->points(Model::Target)[point], from);
  QCOMPARE(pr->undoStack()->index(), steps);
}

void GuiTest::hiddenGlyphIsNotGrabbed() {
  // From the subject's right (the base is modelled in the canonical frame),
  // the left cheek's glyph projects onto the right side of the face, which
  // is in front of it: a press there turns the camera instead of grabbing
  // the hidden glyph.
  MeshView* bv = w_->view(Model::Base);
  bv->setPreset(MeshView::Preset::Side);
  bv->render();
  const ft::Points& bpos = w_->project()->base()->neutral.positions;
  const int point = 2 + ft::lm::LeftCheek;
  const ft::Vec3 cheek = bpos[size_t(basePts_[point])];
  const QPoint at = widgetPos(bv, cheek);
  const int front = bv->pickVertex(at);
  QVERIFY(front >= 0);
  const double gap = (bpos[size_t(front)] - cheek).norm() / ft::boundingDiagonal(bpos);
  QVERIFY2(gap > 0.1, qPrintable(QString("the surface under the cheek is only %1 diagonals from it").arg(gap)));
  QVERIFY(bv->glyphAt(at) != point);
  bv->setPreset(MeshView::Preset::Front);
  bv->render();
  QCOMPARE(bv->glyphAt(widgetPos(bv, cheek)), point);
}

void GuiTest::overlappingClipsAdd() {
  const auto names = w_->project()->poseNames();
  const QString a = QString::fromStdString(names[0]), b = QString::fromStdString(names[1]);
  w_->addClip(a, 0.0, 2.0);
  w_->addClip(b, 1.0, 3.0);
  w_->addClip(a, 1.0, 3.0);  // the same pose twice, overlapping: weights add
  const ft::Timeline& t = w_->project()->timeline();
  QCOMPARE(int(t.clips.size()), 3);
  const double at = 1.5;
  const auto w = t.weightsAt(at, names);
  QVERIFY(w[0] > 0 && w[1] > 0);
  QVERIFY(qFuzzyCompare(w[0], t.clips[0].weightAt(at) + t.clips[2].weightAt(at)));
  QVERIFY(qFuzzyCompare(w[1], t.clips[1].weightAt(at)));
  // The target shows neutral + sum w * transferred at the cursor.
  w_->setTime(at);
  ft::Points expect;
  ft::evaluateFrame(w_->project()->target()->positions, w_->project()->transferredPoses(), w, expect);
  const auto& shown = w_->view(Model::Target)->positions();
  QVERIFY((shown[0] - expect[0]).norm() < 1e-12);
  // Undo removes the last clip, redo brings it back.
  w_->project()->undoStack()->undo();
  QCOMPARE(int(w_->project()->timeline().clips.size()), 2);
  w_->project()->undoStack()->redo();
  QCOMPARE(int(w_->project()->timeline().clips.size()), 3);
}

void GuiTest::timelineDragIsUndoable() {
  TimelineWidget* tl = w_->timelineWidget();
  const QRectF r = tl->clipRect(1);
  const double start = w_->project()->timeline().clips[1].start;
  const QPoint from = r.center().toPoint(), to = from + QPoint(int(tl->pixelsPerSecond() * 0.5), 0);
  QTest::mousePress(tl, Qt::LeftButton, Qt::NoModifier, from);
  QMouseEvent move(QEvent::MouseMove, to, Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(tl, &move);
  QTest::mouseRelease(tl, Qt::LeftButton, Qt::NoModifier, to);
  QCOMPARE(tl->selected(), 1);
  QVERIFY(std::abs(w_->project()->timeline().clips[1].start - (start + 0.5)) < 0.05);
  w_->project()->undoStack()->undo();
  QCOMPARE(w_->project()->timeline().clips[1].start, start);
}

namespace {

// A Live Link Face take of 2 s at 60 fps: the jaw opens steadily, the left
// eye blinks every half second, the left smile is recorded but never moves,
// and the head turns (a rotation, which drives no pose).
QString writeTake(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::WriteOnly)) return {};
  QTextStream out(&f);
  out << "Timecode,BlendShapeCount,EyeBlinkLeft,JawOpen,MouthSmileLeft,HeadYaw\n";
  for (int k = 0; k < 120; ++k)
    out << QStringLiteral("01:00:%1:%2.000,3,%3,%4,0,0.1\n")
               .arg(k / 60, 2, 10, QChar('0'))
               .arg(k % 60, 2, 10, QChar('0'))
               .arg((k % 30) / 29.0, 0, 'g', 17)
               .arg(k / 119.0, 0, 'g', 17);
  return path;
}

// Press at `from`, one move, release at `to`: a drag on the timeline.
void dragOn(QWidget* w, QPoint from, QPoint to) {
  QTest::mousePress(w, Qt::LeftButton, Qt::NoModifier, from);
  QMouseEvent move(QEvent::MouseMove, to, w->mapToGlobal(to), Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(w, &move);
  QTest::mouseRelease(w, Qt::LeftButton, Qt::NoModifier, to);
}

// One clip's weight of every pose at t.
std::vector<double> clipWeights(const ft::Clip& c, double t, const std::vector<std::string>& names) {
  std::vector<double> w(names.size(), 0.0);
  c.addWeightsAt(t, names, w);
  return w;
}

bool near(const std::vector<double>& a, const std::vector<double>& b, double tol = 1e-9) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (!(std::abs(a[i] - b[i]) <= tol)) return false;
  return true;
}

double maxDistance(const ft::Points& a, const ft::Points& b) {
  double d = 0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

// The demo project in a shown window with its setup computed, prompts off.
bool openDemo(MainWindow& m) {
  m.setPromptsEnabled(false);
  m.resize(1200, 760);
  m.show();
  return QTest::qWaitForWindowExposed(&m) && m.openProject(QStringLiteral(FT_SOURCE_DIR "/data/demo.ftproj")) &&
         m.computeSetupBlocking();
}

}  // namespace

void GuiTest::liveLinkTakeAsOneClip() {
  MainWindow m;
  QVERIFY(openDemo(m));
  Project* pr = m.project();
  pr->setTimeline(ft::Timeline{});
  const QString csv = writeTake(tmp_.filePath("take.csv"));
  QVERIFY(m.importLiveLink(csv));
  QCOMPARE(int(pr->animations().size()), 1);
  const Project::Animation& a = pr->animations()[0];
  QCOMPARE(a.kind, QStringLiteral("livelink"));
  QCOMPARE(a.name, QStringLiteral("take"));
  // The mapped poses, in base order; the head rotation drives none.
  QCOMPARE(a.keys.poses, (std::vector<std::string>{"eyeBlink_L", "jawOpen", "mouthSmile_L"}));
  QCOMPARE(a.keys.times.size(), size_t(120));
  QVERIFY(std::abs(a.keys.duration() - 119 / 60.0) < 1e-9);
  QVERIFY(std::abs(a.keys.weights[60][1] - 60 / 119.0) < 1e-12);
  QVERIFY(std::abs(a.keys.weights[45][0] - 15 / 29.0) < 1e-12);

  // One clip, at 1 s, as long as the take.
  m.addAnimationClip(0, 1.0);
  QCOMPARE(int(pr->timeline().clips.size()), 1);
  const ft::Clip clip = pr->timeline().clips[0];
  QVERIFY(clip.isAnimation());
  QCOMPARE(clip.start, 1.0);
  QVERIFY(std::abs(clip.end - (1.0 + 119 / 60.0)) < 1e-12);
  QCOMPARE(m.timelineWidget()->selected(), 0);

  // Scrubbed to key 60, the target is neutral + the take's weights there
  // times the transferred poses.
  const auto names = pr->poseNames();
  auto expectedAt = [&](double t) {
    ft::Points out;
    ft::evaluateFrame(pr->target()->positions, pr->transferredPoses(), pr->timeline().weightsAt(t, names), out);
    return out;
  };
  const int jaw = pr->base()->poseIndex("jawOpen"), blink = pr->base()->poseIndex("eyeBlink_L");
  m.setTime(1.0 + 1.0);
  {
    const auto w = pr->timeline().weightsAt(2.0, names);
    QVERIFY(std::abs(w[size_t(jaw)] - 60 / 119.0) < 1e-9);
    QVERIFY(std::abs(w[size_t(blink)] - 0.0) < 1e-9);  // row 60 starts a blink
    QVERIFY(maxDistance(m.view(Model::Target)->positions(), expectedAt(2.0)) < 1e-12);
    QVERIFY(maxDistance(m.view(Model::Target)->positions(), pr->target()->positions) > 0);
  }

  // Moved by a drag: the same curves half a second later; one undo step.
  TimelineWidget* tl = m.timelineWidget();
  const double pps = tl->pixelsPerSecond();
  const QPoint mid = tl->clipRect(0).center().toPoint();
  dragOn(tl, mid, mid + QPoint(int(pps * 0.5), 0));
  QVERIFY(std::abs(pr->timeline().clips[0].start - 1.5) < 1e-9);
  QCOMPARE(pr->timeline().clips[0].offset, 0.0);
  QVERIFY(near(pr->timeline().weightsAt(2.5, names), clipWeights(clip, 2.0, names)));
  pr->undoStack()->undo();
  QCOMPARE(pr->timeline().clips[0].start, 1.0);

  // Trimmed from the front by 0.5 s: the keys stay where they were.
  const QRectF r = tl->clipRect(0);
  const QPoint edge(int(r.left()) + 2, int(r.center().y()));
  const int beforeTrim = pr->undoStack()->index();
  dragOn(tl, edge, edge + QPoint(int(pps * 0.5), 0));
  const ft::Clip trimmed = pr->timeline().clips[0];
  QVERIFY(std::abs(trimmed.start - 1.5) < 1e-9);
  QVERIFY(std::abs(trimmed.offset - 0.5) < 1e-9);
  QCOMPARE(trimmed.end, clip.end);
  QCOMPARE(pr->timeline().weightsAt(1.4, names), std::vector<double>(names.size(), 0.0));
  for (double t : {1.6, 2.0, 2.9}) QVERIFY(near(pr->timeline().weightsAt(t, names), clipWeights(clip, t, names)));
  // The end cannot be pulled past the take's last key.
  const QRectF r2 = tl->clipRect(0);
  const QPoint end(int(r2.right()) - 2, int(r2.center().y()));
  dragOn(tl, end, end + QPoint(int(pps * 2), 0));
  QVERIFY(std::abs(pr->timeline().clips[0].end - clip.end) < 1e-9);
  while (pr->undoStack()->index() > beforeTrim) pr->undoStack()->undo();
  QCOMPARE(pr->timeline().clips[0].offset, 0.0);
  QCOMPARE(pr->timeline().clips[0].start, 1.0);

  // Keys are editable: the key editor's widgets edit the clip, undoably.
  m.selectClipKey(1, 60);  // jawOpen, key 61
  QVERIFY(std::abs(m.timelineWidget()->time() - 2.0) < 1e-9);  // the cursor went to the key
  auto* keyWeight = m.findChild<QDoubleSpinBox*>(QStringLiteral("keyWeight"));
  auto* keyPose = m.findChild<QComboBox*>(QStringLiteral("keyPose"));
  auto* keyIndex = m.findChild<QSpinBox*>(QStringLiteral("keyIndex"));
  QVERIFY(keyWeight && keyPose && keyIndex);
  QCOMPARE(keyPose->currentText(), QStringLiteral("jawOpen"));
  QCOMPARE(keyIndex->value(), 61);
  QVERIFY(std::abs(keyWeight->value() - 60 / 119.0) < 1e-3);
  const int steps = pr->undoStack()->index();
  keyWeight->setValue(0.9);
  QCOMPARE(pr->timeline().clips[0].keys.weights[60][1], 0.9);
  QCOMPARE(pr->undoStack()->index(), steps + 1);
  QVERIFY(std::abs(pr->timeline().weightsAt(2.0, names)[size_t(jaw)] - 0.9) < 1e-12);
  QVERIFY(maxDistance(m.view(Model::Target)->positions(), expectedAt(2.0)) < 1e-12);  // the view followed
  keyPose->setCurrentIndex(0);  // eyeBlink_L at the same key
  QCOMPARE(keyWeight->value(), 0.0);
  pr->undoStack()->undo();
  QVERIFY(std::abs(pr->timeline().clips[0].keys.weights[60][1] - 60 / 119.0) < 1e-12);
  QVERIFY(!m.setClipKey(0, 3, 0, 1.0));   // no fourth pose
  QVERIFY(!m.setClipKey(0, 0, 120, 1.0));  // no key 121

  // Expanded: one clip per pose that moves (the smile never does), the same sum.
  QVERIFY(m.expandAnimationClip(0));
  const ft::Timeline expanded = pr->timeline();
  QCOMPARE(int(expanded.clips.size()), 2);
  QCOMPARE(expanded.clips[0].keys.poses, std::vector<std::string>{"eyeBlink_L"});
  QCOMPARE(expanded.clips[1].keys.poses, std::vector<std::string>{"jawOpen"});
  for (double t : {1.0, 1.37, 2.0, 2.5, 2.98}) {
    QVERIFY(near(expanded.weightsAt(t, names), clipWeights(clip, t, names), 1e-12));
  }
  pr->undoStack()->undo();
  QCOMPARE(int(pr->timeline().clips.size()), 1);

  // Exported frames are the clip's: frame 60 at 30 fps is t = 2 s.
  const QString dir = tmp_.filePath("take_seq");
  ft::ObjSequenceOptions o;
  o.fps = 30;
  QCOMPARE(exportObjSequence(*pr, dir, 60, 60, o), size_t(1));
  const ft::Points frame = ft::readObjPositions(QDir(dir).filePath("frame_0060.obj").toStdString());
  QVERIFY(maxDistance(frame, expectedAt(2.0)) < 1e-3);

  // The project remembers the take and the clip with its keys.
  const QString file = tmp_.filePath("take.ftproj");
  QVERIFY(m.saveProject(file));
  MainWindow other;
  other.setPromptsEnabled(false);
  QVERIFY(other.openProject(file));
  QCOMPARE(int(other.project()->animations().size()), 1);
  QCOMPARE(other.project()->animations()[0].keys.weights, a.keys.weights);
  QCOMPARE(int(other.project()->timeline().clips.size()), 1);
  QCOMPARE(other.project()->timeline().clips[0].keys.weights, pr->timeline().clips[0].keys.weights);

  // A take with nothing the base has is refused, naming the file.
  const QString none = tmp_.filePath("nothing.csv");
  {
    QFile f(none);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("Timecode,BlendShapeCount,TongueOut\n00:00:00:00,1,0.5\n");
  }
  QVERIFY(!m.importLiveLink(none));
  QVERIFY2(m.statusBar()->currentMessage().contains(none), qPrintable(m.statusBar()->currentMessage()));
  QCOMPARE(int(pr->animations().size()), 1);
  m.project()->setModified(false);
  other.project()->setModified(false);
}

void GuiTest::objSequenceAsOneClip() {
  MainWindow m;
  QVERIFY(openDemo(m));
  Project* pr = m.project();
  pr->setTimeline(ft::Timeline{});
  // Five frames of the base at 10 fps: the jaw opening by quarters.
  const ft::BaseModel& base = *pr->base();
  const int jaw = base.poseIndex("jawOpen");
  const ft::Points jawD = base.poses[size_t(jaw)].displacement;
  const ft::Points jawT = pr->transferredPoses()[size_t(jaw)];
  const size_t ownPoses = base.poses.size();
  const QString dir = tmp_.filePath("jaw_frames");
  ft::ObjSequenceOptions o;
  o.name = "jaw";
  o.fps = 10;
  ft::writeObjSequence(dir.toStdString(), base.neutral, 5,
                       [&](size_t k, ft::Points& out) {
                         out = base.neutral.positions;
                         for (size_t v = 0; v < out.size(); ++v) out[v] += 0.25 * double(k) * jawD[v];
                       },
                       o);
  QVERIFY(m.importObjSequence(dir));
  // The frames are key poses: in the setup's transfer, not in the pose list.
  QCOMPARE(pr->base()->poses.size(), ownPoses + 5);
  QCOMPARE(pr->transferredPoses().size(), ownPoses + 5);
  QCOMPARE(m.findChild<QListWidget*>(QStringLiteral("poseList"))->count(), int(ownPoses));
  const Project::Animation& a = pr->animations().back();
  QCOMPARE(a.kind, QStringLiteral("obj_sequence"));
  QCOMPARE(a.keys.poses.front(), std::string("jaw_0001"));
  QCOMPARE(a.keys.times, (std::vector<double>{0, 0.1, 0.2, 0.3, 0.4}));

  m.addAnimationClip(int(pr->animations().size()) - 1, 0.0);
  // Between frames 2 and 3 (0.5 and 0.75 of the jaw): 0.625 of it, on the
  // base as read, and on the target as the transfer is linear.
  m.setTime(0.25);
  const ft::Points& shownBase = m.view(Model::Base)->positions();
  const ft::Points& shownTarget = m.view(Model::Target)->positions();
  double baseErr = 0, targetErr = 0, jawSize = 0;
  for (size_t v = 0; v < shownBase.size(); ++v)
    baseErr = std::max(baseErr, (shownBase[v] - (base.neutral.positions[v] + 0.625 * jawD[v])).norm());
  for (size_t v = 0; v < shownTarget.size(); ++v) {
    targetErr = std::max(targetErr, (shownTarget[v] - (pr->target()->positions[v] + 0.625 * jawT[v])).norm());
    jawSize = std::max(jawSize, jawT[v].norm());
  }
  QVERIFY2(baseErr < 1e-4, qPrintable(QString::number(baseErr)));  // OBJ text keeps 6 decimals
  QVERIFY2(targetErr < 1e-4 * std::max(1.0, jawSize), qPrintable(QString::number(targetErr)));
  QVERIFY(jawSize > 0);

  // Exports: the glb carries the frames as morph targets; one OBJ per pose does not.
  const QString glb = tmp_.filePath("jaw.glb");
  exportGlb(*pr, glb);
  QCOMPARE(ft::readGltfBase(glb.toStdString()).poses.size(), ownPoses + 5);
  const QString poses = tmp_.filePath("jaw_poses");
  QCOMPARE(exportPoseObjs(*pr, poses), ownPoses);
  QCOMPARE(size_t(QDir(poses).entryList({"*.obj"}, QDir::Files).size()), ownPoses);

  // The same folder twice would make the frame names ambiguous.
  QVERIFY(!m.importObjSequence(dir));
  QVERIFY2(m.statusBar()->currentMessage().contains(QStringLiteral("jaw_0001")), qPrintable(m.statusBar()->currentMessage()));
  // Reopened, the frames come back as poses, so the clip plays the same.
  const QString file = tmp_.filePath("jaw.ftproj");
  QVERIFY(m.saveProject(file));
  MainWindow other;
  other.setPromptsEnabled(false);
  QVERIFY(other.openProject(file));
  QCOMPARE(other.project()->base()->poses.size(), ownPoses + 5);
  QCOMPARE(other.project()->keyPoseStart(), int(ownPoses));
  QCOMPARE(other.project()->timeline().weightsAt(0.25, other.project()->poseNames()),
           pr->timeline().weightsAt(0.25, pr->poseNames()));
  m.project()->setModified(false);
  other.project()->setModified(false);
}

void GuiTest::gltfAnimationAsOneClip() {
  // The demo base as a glb with a weights animation of its own: it is
  // offered as an animation as soon as the base is open.
  const QString demo = QStringLiteral(FT_SOURCE_DIR "/data/demo");
  const ft::BaseModel obj = ft::loadBase((demo + "/base/neutral.obj").toStdString(), (demo + "/base/shapes").toStdString());
  std::vector<std::string> names;
  std::vector<ft::Points> shapes;
  for (const auto& p : obj.poses) names.push_back(p.name), shapes.push_back(p.displacement);
  ft::WeightsAnimation anim;
  anim.name = "talk";
  anim.times = {0.5, 1.0, 1.5};
  const int jaw = obj.poseIndex("jawOpen"), smile = obj.poseIndex("mouthSmile_L");
  for (int k = 0; k < 3; ++k) {
    std::vector<double> w(names.size(), 0.0);
    w[size_t(jaw)] = 0.5 * k;
    w[size_t(smile)] = k == 1 ? 1.0 : 0.0;
    anim.weights.push_back(w);
  }
  const QString glb = tmp_.filePath("talking_base.glb");
  ft::writeGltf(glb.toStdString(), obj.neutral, obj.neutral.positions, names, shapes, &anim);
  MainWindow m;
  m.setPromptsEnabled(false);
  QVERIFY(m.openBase(glb, QString()));
  const Project* pr = m.project();
  QCOMPARE(int(pr->animations().size()), 1);
  const Project::Animation& a = pr->animations()[0];
  QCOMPARE(a.name, QStringLiteral("talk"));
  QCOMPARE(a.kind, QStringLiteral("gltf"));
  // Only the poses it moves, and times from its first key.
  QCOMPARE(a.keys.poses, (std::vector<std::string>{"jawOpen", "mouthSmile_L"}));
  QCOMPARE(a.keys.times, (std::vector<double>{0, 0.5, 1.0}));
  m.addAnimationClip(0, 2.0);
  const auto w = pr->timeline().weightsAt(2.75, pr->poseNames());
  QVERIFY(std::abs(w[size_t(jaw)] - 0.75) < 1e-6);
  QVERIFY(std::abs(w[size_t(smile)] - 0.5) < 1e-6);
  // Saved, it is not written as an import: it comes with the base.
  const nlohmann::json j = nlohmann::json::parse(pr->toJson(tmp_.path()));
  QVERIFY(!j["base"].contains("animations"));
  m.project()->setModified(false);
}

void GuiTest::exportGlbAndObjSequence() {
  const Project& pr = *w_->project();
  const QString glb = tmp_.filePath("out.glb");
  exportGlb(pr, glb);
  QVERIFY(QFileInfo::exists(glb));
  const ft::BaseModel back = ft::readGltfBase(glb.toStdString());
  QCOMPARE(back.poses.size(), pr.base()->poses.size());
  QCOMPARE(back.neutral.vertexCount(), pr.target()->vertexCount());
  QCOMPARE(int(back.sequences.size()), 1);
  const auto track = ft::sampleTimeline(pr.timeline(), pr.poseNames());
  QCOMPARE(back.sequences[0].times.size(), track.times.size());

  const QString dir = tmp_.filePath("seq");
  ft::ObjSequenceOptions o;
  o.name = "face";
  o.fps = 30;
  QCOMPARE(exportObjSequence(pr, dir, 0, 30, o), size_t(31));
  const QStringList objs = QDir(dir).entryList({"face_*.obj"}, QDir::Files);
  QCOMPARE(objs.size(), 31);
  QVERIFY(objs.contains("face_0000.obj") && objs.contains("face_0030.obj"));

  // The point caches hold the same frames as the OBJ sequence.
  const QString pc2 = tmp_.filePath("take.pc2"), mdd = tmp_.filePath("take.mdd");
  QCOMPARE(exportPointCache(pr, pc2, PointCacheFormat::Pc2, 0, 30, 30), size_t(31));
  QCOMPARE(exportPointCache(pr, mdd, PointCacheFormat::Mdd, 0, 30, 30), size_t(31));
  const ft::PointCache pcache = ft::readPc2(pc2.toStdString());
  const ft::PointCache mcache = ft::readMdd(mdd.toStdString());
  QCOMPARE(pcache.frames.size(), size_t(31));
  QCOMPARE(pcache.info.points, pr.target()->vertexCount());
  QVERIFY(std::abs(mcache.info.fps() - 30) < 1e-3);
  const ft::Points objFrame = ft::readObjPositions(QDir(dir).filePath("face_0015.obj").toStdString());
  double err = 0;
  for (size_t v = 0; v < objFrame.size(); ++v)
    err = std::max({err, (pcache.frames[15][v] - objFrame[v]).norm(), (mcache.frames[15][v] - objFrame[v]).norm()});
  QVERIFY2(err < 1e-3, qPrintable(QString("point cache frame 15 differs from face_0015.obj by %1").arg(err)));

  const QString poses = tmp_.filePath("poses");
  QCOMPARE(exportPoseObjs(pr, poses), pr.base()->poses.size());
  QCOMPARE(size_t(QDir(poses).entryList({"*.obj"}, QDir::Files).size()), pr.base()->poses.size());
}

namespace {

// Calls `handle` on the modal dialog of type T once one is up (polling every
// 20 ms while the dialog's own event loop runs) until `handle` returns true
// or `timeoutMs` pass. seen() says whether a T came up. The watch ends with
// the object, so a handler never outlives the test that set it.
class DialogWatch {
public:
  template <class T>
  static std::unique_ptr<DialogWatch> on(std::function<bool(T*)> handle, int timeoutMs = 20000) {
    std::unique_ptr<DialogWatch> w(new DialogWatch);
    DialogWatch* self = w.get();
    self->clock_.start();
    self->timer_.setInterval(20);
    QObject::connect(&self->timer_, &QTimer::timeout, [self, handle, timeoutMs] {
      T* d = qobject_cast<T*>(QApplication::activeModalWidget());
      if (d && d->isVisible()) {
        self->seen_ = true;
        if (handle(d)) self->timer_.stop();
      }
      if (self->clock_.elapsed() > timeoutMs) self->timer_.stop();
    });
    self->timer_.start();
    return w;
  }
  bool seen() const { return seen_; }

private:
  DialogWatch() = default;
  QTimer timer_;
  QElapsedTimer clock_;
  bool seen_ = false;
};

// Clicks `which` on the next message box that has it, and keeps its text.
std::unique_ptr<DialogWatch> answerMessageBox(QMessageBox::StandardButton which, QString* text = nullptr) {
  return DialogWatch::on<QMessageBox>([=](QMessageBox* box) {
    QAbstractButton* b = box->button(which);
    if (!b) return false;
    if (text) *text = box->text();
    b->click();
    return true;
  });
}

ExportDialog* exportDialog(Project* project, QWidget* parent, int kind, const QString& path) {
  auto* d = new ExportDialog(project, parent);
  d->setAttribute(Qt::WA_DeleteOnClose, false);
  d->findChild<QComboBox*>(QStringLiteral("exportKind"))->setCurrentIndex(kind);
  d->findChild<QLineEdit*>(QStringLiteral("exportPath"))->setText(path);
  d->show();
  return d;
}

void clickExport(ExportDialog* d) { d->findChild<QPushButton*>(QStringLiteral("exportButton"))->click(); }

nlohmann::json cliInfo(const QString& path) {
  QProcess p;
  p.start(QStringLiteral(FT_CLI), {QStringLiteral("info"), QStringLiteral("--json"), path});
  if (!p.waitForFinished(60000) || p.exitCode() != 0) return nlohmann::json();
  return nlohmann::json::parse(p.readAllStandardOutput().toStdString(), nullptr, false);
}

QByteArray readAll(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

}  // namespace

void GuiTest::exportDialogAsksBeforeOverwriting() {
  const QString glb = tmp_.filePath("dialog.glb");
  {
    QFile f(glb);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("not a glb yet");
  }
  std::unique_ptr<ExportDialog> d(exportDialog(w_->project(), w_, 0, glb));
  // No: the file stays as it was and the dialog stays open.
  QString asked;
  auto seen = answerMessageBox(QMessageBox::No, &asked);
  clickExport(d.get());
  QVERIFY2(seen->seen(), "no question before overwriting");
  QVERIFY2(asked.contains(glb) && asked.contains(QStringLiteral("Overwrite")), qPrintable(asked));
  QCOMPARE(readAll(glb), QByteArray("not a glb yet"));
  QVERIFY(d->isVisible());
  QCOMPARE(d->result(), int(QDialog::Rejected));
  // Yes: it is replaced by the export, and the dialog closes as accepted.
  seen = answerMessageBox(QMessageBox::Yes);
  clickExport(d.get());
  QVERIFY(seen->seen());
  QCOMPARE(d->result(), int(QDialog::Accepted));
  QVERIFY(!d->isVisible());
  QCOMPARE(ft::readGltfBase(glb.toStdString()).poses.size(), w_->project()->base()->poses.size());
  // A fresh path is written without a question.
  const QString fresh = tmp_.filePath("dialog_fresh.glb");
  d.reset(exportDialog(w_->project(), w_, 0, fresh));
  seen = answerMessageBox(QMessageBox::No);
  clickExport(d.get());
  QVERIFY2(!seen->seen(), "asked although nothing was there");
  QVERIFY(QFileInfo::exists(fresh));
  QCOMPARE(d->result(), int(QDialog::Accepted));
}

void GuiTest::exportDialogShowsProgressAndCancels() {
  // 601 frames take seconds: the progress dialog comes up, its bar moves,
  // and Cancel stops the writing between frames.
  const QString dir = tmp_.filePath("cancelled_seq");
  std::unique_ptr<ExportDialog> d(exportDialog(w_->project(), w_, 1, dir));
  d->findChild<QSpinBox*>(QStringLiteral("exportFirst"))->setValue(0);
  d->findChild<QSpinBox*>(QStringLiteral("exportLast"))->setValue(600);
  int valueAtCancel = -1, maximum = -1;
  QString label;
  auto progressSeen = DialogWatch::on<QProgressDialog>([&](QProgressDialog* p) {
    if (p->value() <= 0) return false;  // wait for the first progress
    valueAtCancel = p->value();
    maximum = p->maximum();
    label = p->labelText();
    QPushButton* cancel = p->findChild<QPushButton*>();
    if (!cancel) return false;
    cancel->click();  // as the user does
    return true;
  });
  auto errorSeen = answerMessageBox(QMessageBox::Ok);
  QElapsedTimer clock;
  clock.start();
  clickExport(d.get());
  QVERIFY2(progressSeen->seen(), "no progress dialog");
  QVERIFY2(valueAtCancel > 0 && valueAtCancel < maximum,
           qPrintable(QString("progress %1 of %2 at the cancel").arg(valueAtCancel).arg(maximum)));
  QVERIFY2(label.contains(dir), qPrintable(label));
  QVERIFY2(!errorSeen->seen(), "cancelling reported an error");
  const int written = QDir(dir).entryList({"frame_*.obj"}, QDir::Files).size();
  QVERIFY2(written > 0 && written < 601, qPrintable(QString::number(written)));
  QVERIFY(!QFileInfo::exists(QDir(dir).filePath("frame.json")));  // the manifest comes last
  QVERIFY(d->isVisible());  // still open, to try again
  QCOMPARE(d->result(), int(QDialog::Rejected));
  qInfo("cancelled after %d of 601 frames, %lld ms", written, clock.elapsed());
}

void GuiTest::exportDialogFilesReadBackByCli() {
  // What the dialog writes, as the command line's `info` reads it.
  const Project& pr = *w_->project();
  const int frames = 31;
  const auto track = ft::sampleTimeline(pr.timeline(), pr.poseNames());
  auto run = [&](int kind, const QString& path) {
    std::unique_ptr<ExportDialog> d(exportDialog(w_->project(), w_, kind, path));
    d->findChild<QSpinBox*>(QStringLiteral("exportFirst"))->setValue(0);
    d->findChild<QSpinBox*>(QStringLiteral("exportLast"))->setValue(frames - 1);
    d->findChild<QDoubleSpinBox*>(QStringLiteral("exportFps"))->setValue(30);
    clickExport(d.get());
    return d->result() == QDialog::Accepted;
  };
  const QString glb = tmp_.filePath("cli/take.glb"), seq = tmp_.filePath("cli/seq"), pc2 = tmp_.filePath("cli/take.pc2"),
                mdd = tmp_.filePath("cli/take.mdd"), poses = tmp_.filePath("cli/poses");
  QDir().mkpath(tmp_.filePath("cli"));
  QVERIFY(run(0, glb) && run(1, seq) && run(3, pc2) && run(4, mdd) && run(2, poses));

  const nlohmann::json g = cliInfo(glb);
  QVERIFY2(g.is_object(), "facetransfer info failed on the glb");
  QCOMPARE(g["morph_targets"].get<size_t>(), pr.base()->poses.size());
  QCOMPARE(g["vertices"].get<size_t>(), pr.target()->vertexCount());
  QCOMPARE(g["animations"].size(), size_t(1));
  QCOMPARE(g["animations"][0]["keys"].get<size_t>(), track.times.size());

  const nlohmann::json o = cliInfo(seq);
  QVERIFY2(o.is_object(), "facetransfer info failed on the OBJ sequence");
  QCOMPARE(QString::fromStdString(o["kind"].get<std::string>()), QStringLiteral("obj-sequence"));
  QCOMPARE(o["frames"].get<int>(), frames);
  QCOMPARE(o["first_frame"].get<int>(), 0);
  QCOMPARE(o["last_frame"].get<int>(), frames - 1);
  QCOMPARE(o["vertices"].get<size_t>(), pr.target()->vertexCount());
  QCOMPARE(o["manifest"]["fps"].get<double>(), 30.0);

  for (const QString& cache : {pc2, mdd}) {
    const nlohmann::json c = cliInfo(cache);
    QVERIFY2(c.is_object(), qPrintable("facetransfer info failed on " + cache));
    QCOMPARE(c["frames"].get<int>(), frames);
    QCOMPARE(c["points"].get<size_t>(), pr.target()->vertexCount());
  }
  QVERIFY(std::abs(cliInfo(mdd)["fps"].get<double>() - 30) < 1e-3);

  const QStringList objs = QDir(poses).entryList({"*.obj"}, QDir::Files);
  QCOMPARE(size_t(objs.size()), size_t(pr.keyPoseStart()));
  const nlohmann::json one = cliInfo(QDir(poses).filePath(objs.first()));
  QCOMPARE(one["vertices"].get<size_t>(), pr.target()->vertexCount());
}

void GuiTest::recentFilesMenu() {
  QSettings().remove(QStringLiteral("recent"));
  MainWindow m;
  m.setPromptsEnabled(false);
  auto* recent = m.findChild<QMenu*>(QStringLiteral("recentMenu"));
  QVERIFY(recent);
  QVERIFY(!recent->isEnabled());  // nothing opened yet
  QVERIFY(m.openProject(QStringLiteral(FT_SOURCE_DIR "/data/demo.ftproj")));
  const QString a = tmp_.filePath("recent/a.ftproj"), b = tmp_.filePath("recent/b.ftproj");
  QDir().mkpath(tmp_.filePath("recent"));
  QVERIFY(m.saveProject(a));
  QVERIFY(m.saveProject(b));
  auto entries = [](QMenu* menu) {
    QStringList names;
    for (QAction* act : menu->actions()) names << act->text().section(QStringLiteral("   "), 0, 0);
    return names;
  };
  QCOMPARE(entries(recent), (QStringList{"b.ftproj", "a.ftproj", "demo.ftproj"}));
  QVERIFY(recent->isEnabled());
  // Opening moves a file to the top; the list is shared with a new window.
  QVERIFY(m.openProject(a));
  QCOMPARE(entries(recent), (QStringList{"a.ftproj", "b.ftproj", "demo.ftproj"}));
  MainWindow other;
  other.setPromptsEnabled(false);
  QCOMPARE(entries(other.findChild<QMenu*>(QStringLiteral("recentMenu"))), entries(recent));
  // Choosing an entry opens it.
  recent->actions().at(1)->trigger();
  QCOMPARE(m.project()->projectFile(), QFileInfo(b).absoluteFilePath());
  QCOMPARE(entries(recent).first(), QStringLiteral("b.ftproj"));
  // At most eight, the oldest dropped first.
  for (int k = 0; k < 8; ++k) QVERIFY(m.saveProject(tmp_.filePath(QStringLiteral("recent/n%1.ftproj").arg(k))));
  QCOMPARE(recent->actions().size(), 8);
  QCOMPARE(entries(recent).first(), QStringLiteral("n7.ftproj"));
  QVERIFY(!entries(recent).contains(QStringLiteral("demo.ftproj")));
  // An entry whose file is gone is reported by name; the project stays.
  QVERIFY(QFile::remove(tmp_.filePath("recent/n6.ftproj")));
  recent->actions().at(1)->trigger();
  QVERIFY2(m.statusBar()->currentMessage().contains(QStringLiteral("n6.ftproj")), qPrintable(m.statusBar()->currentMessage()));
  QCOMPARE(m.project()->projectFile(), QFileInfo(tmp_.filePath("recent/n7.ftproj")).absoluteFilePath());
  QVERIFY(m.project()->base());
  m.project()->setModified(false);
}

void GuiTest::unsavedChangesPrompt() {
  // Prompts on, as for a user: closing (or File > New) with unsaved
  // changes asks Save / Discard / Cancel, and each does what it says.
  MainWindow m;
  m.show();
  QVERIFY(QTest::qWaitForWindowExposed(&m));
  QVERIFY(m.openProject(QStringLiteral(FT_SOURCE_DIR "/data/demo.ftproj")));
  const QString file = tmp_.filePath("prompt/p.ftproj");
  QDir().mkpath(tmp_.filePath("prompt"));
  QVERIFY(m.saveProject(file));
  const QByteArray saved = readAll(file);
  const size_t clips = m.project()->timeline().clips.size();
  const QString pose = QString::fromStdString(m.project()->poseNames()[0]);

  // Cancel: nothing happens.
  m.addClip(pose, 5.0, 6.0);
  QVERIFY(m.project()->isModified());
  QString asked;
  auto seen = answerMessageBox(QMessageBox::Cancel, &asked);
  QVERIFY(!m.close());
  QVERIFY(seen->seen());
  QVERIFY2(asked.contains(QStringLiteral("unsaved changes")), qPrintable(asked));
  QVERIFY(m.isVisible());
  QVERIFY(m.project()->isModified());
  QCOMPARE(m.project()->timeline().clips.size(), clips + 1);
  // The same question guards File > New; Cancel keeps the document.
  seen = answerMessageBox(QMessageBox::Cancel);
  m.findChild<QAction*>(QStringLiteral("newProjectAction"))->trigger();
  QVERIFY(seen->seen());
  QVERIFY(m.project()->base());
  QCOMPARE(m.project()->projectFile(), QFileInfo(file).absoluteFilePath());

  // Discard: the window closes and the file is as it was saved.
  seen = answerMessageBox(QMessageBox::Discard);
  QVERIFY(m.close());
  QVERIFY(seen->seen());
  QVERIFY(!m.isVisible());
  QCOMPARE(readAll(file), saved);
  QVERIFY(!QFileInfo::exists(m.autosavePath()));  // a clean exit leaves no autosave

  // Save: the edit is written before the window closes.
  m.show();
  QVERIFY(QTest::qWaitForWindowExposed(&m));
  m.addClip(pose, 7.0, 8.0);
  seen = answerMessageBox(QMessageBox::Save);
  QVERIFY(m.close());
  QVERIFY(seen->seen());
  QVERIFY(!m.project()->isModified());
  const nlohmann::json j = nlohmann::json::parse(readAll(file).toStdString());
  QCOMPARE(j["timeline"]["clips"].size(), clips + 2);
  QCOMPARE(j["timeline"]["clips"].back()["start"].get<double>(), 7.0);

  // Save on an untitled project asks where; cancelling that keeps the window.
  m.show();
  QVERIFY(QTest::qWaitForWindowExposed(&m));
  m.project()->setProjectFile(QString());
  m.addClip(pose, 9.0, 10.0);
  seen = answerMessageBox(QMessageBox::Save);
  auto where = DialogWatch::on<QFileDialog>([](QFileDialog* d) {
    d->reject();
    return true;
  });
  QVERIFY(!m.close());
  QVERIFY(seen->seen());
  QVERIFY2(where->seen(), "Save on an untitled project asked for no file name");
  QVERIFY(m.isVisible());
  QVERIFY(m.project()->isModified());
  m.setPromptsEnabled(false);
  m.project()->setModified(false);
}

void GuiTest::openingReadsOnAWorker() {
  // While the meshes are read the event loop runs on (a 2 ms timer keeps
  // firing) and the document is untouched; it changes in one step at the end.
  // The read waits for three ticks (or 20 s) before it starts, so a read that
  // blocked the event loop fails here however fast or slow the machine is.
  MainWindow m;
  m.setPromptsEnabled(false);
  int ticks = 0, ticksWithBase = 0;
  QSemaphore ticked;
  m.setWorkerGateForTesting([&ticked] { ticked.tryAcquire(1, 20000); });
  QTimer beat;
  beat.setInterval(2);
  QObject::connect(&beat, &QTimer::timeout, [&] {
    if (++ticks == 3) ticked.release();
    ticksWithBase += m.project()->base() != nullptr;
  });
  beat.start();
  QVERIFY(m.openProject(QStringLiteral(FT_SOURCE_DIR "/data/demo.ftproj")));
  beat.stop();
  m.setWorkerGateForTesting({});
  QVERIFY2(ticks >= 3, "the event loop stood still while the project was read");
  QCOMPARE(ticksWithBase, 0);
  QVERIFY(m.project()->base() && m.project()->target());
  QVERIFY(!m.project()->isModified());
  // A project that fails half way (its target is missing) changes nothing.
  const QString broken = tmp_.filePath("broken/p.ftproj");
  QDir().mkpath(tmp_.filePath("broken"));
  nlohmann::json j = nlohmann::json::parse(readAll(QStringLiteral(FT_SOURCE_DIR "/data/demo.ftproj")).toStdString());
  j["base"]["mesh"] = (QStringLiteral(FT_SOURCE_DIR "/data/") + QString::fromStdString(j["base"]["mesh"].get<std::string>())).toStdString();
  j["base"]["shapes"] = (QStringLiteral(FT_SOURCE_DIR "/data/") + QString::fromStdString(j["base"]["shapes"].get<std::string>())).toStdString();
  j["target"]["mesh"] = "nowhere.obj";
  {
    QFile f(broken);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write(QByteArray::fromStdString(j.dump()));
  }
  const ft::BaseModel* before = m.project()->base();
  QVERIFY(!m.openProject(broken));
  QVERIFY2(m.statusBar()->currentMessage().contains(QStringLiteral("nowhere.obj")), qPrintable(m.statusBar()->currentMessage()));
  QCOMPARE(m.project()->base(), before);
  QCOMPARE(QFileInfo(m.project()->projectFile()).fileName(), QStringLiteral("demo.ftproj"));
}

void GuiTest::projectRoundTrip() {
  const QString file = tmp_.filePath("sub/project.ftproj");
  QDir().mkpath(tmp_.filePath("sub"));
  QVERIFY(w_->saveProject(file));
  QVERIFY(!w_->project()->isModified());
  MainWindow other;
  other.setPromptsEnabled(false);
  QVERIFY(other.openProject(file));
  const Project& a = *w_->project();
  const Project& b = *other.project();
  QCOMPARE(b.points(Model::Base), a.points(Model::Base));
  QCOMPARE(b.points(Model::Target), a.points(Model::Target));
  QCOMPARE(b.timeline().clips.size(), a.timeline().clips.size());
  for (size_t i = 0; i < a.timeline().clips.size(); ++i) {
    QCOMPARE(b.timeline().clips[i].pose, a.timeline().clips[i].pose);
    QCOMPARE(b.timeline().clips[i].start, a.timeline().clips[i].start);
    QCOMPARE(b.timeline().clips[i].end, a.timeline().clips[i].end);
  }
  QCOMPARE(b.basePath(), a.basePath());
  // Paths are stored relative to the project file.
  QFile f(file);
  QVERIFY(f.open(QIODevice::ReadOnly));
  const QByteArray text = f.readAll();
  QVERIFY(text.contains("facetransfer-project/1"));
  QVERIFY(!text.contains("\"mesh\": \"/"));
}

void GuiTest::autosaveRecovery() {
  // An edit after saving goes only into the autosave; a fresh window recovers it.
  Project* pr = w_->project();
  pr->undoStack()->push(new SetPointCommand(pr, Model::Target, 3, targetPts_[0] + 1));
  QVERIFY(w_->autosaveNow());
  const QString autosave = w_->autosavePath();
  QCOMPARE(autosave, pr->projectFile() + ".autosave");
  QVERIFY(QFileInfo::exists(autosave));
  MainWindow fresh;
  fresh.setPromptsEnabled(false);
  QVERIFY(fresh.recoverAutosave(autosave));
  QCOMPARE(fresh.project()->points(Model::Target), pr->points(Model::Target));
  QCOMPARE(fresh.project()->projectFile(), pr->projectFile());
  QVERIFY(fresh.project()->isModified());
  // On start the same thing happens through checkForRecovery.
  MainWindow starting;
  starting.setPromptsEnabled(false);
  QVERIFY(starting.openProject(pr->projectFile()));
  QFile::remove(autosave);
  QVERIFY(w_->autosaveNow());  // newer than the project file
  starting.checkForRecovery();
  QCOMPARE(starting.project()->points(Model::Target)[3], targetPts_[0] + 1);
  pr->undoStack()->undo();
}

// The edits the child process makes before it is killed (see autosaveChild).
namespace killtest {
constexpr int kPoint = 5, kVertexOffset = 7;  // target point 5 moves to its vertex + 7
const char* const kPose = "jawOpen";
constexpr double kStart = 3.5, kEnd = 4.25;
}  // namespace killtest

void GuiTest::autosaveSurvivesKill9() {
  // A copy of the demo project in a fresh folder (saved there, so its paths
  // point back at data/), an app process that edits it and is killed with
  // SIGKILL after its autosave, and a restart with --recover.
  QTemporaryDir dir;
  QVERIFY(dir.isValid());
  const QString proj = dir.filePath("demo.ftproj");
  PointArray before;
  size_t clipsBefore = 0;
  {
    MainWindow copy;
    copy.setPromptsEnabled(false);
    QVERIFY(copy.openProject(QStringLiteral(FT_SOURCE_DIR "/data/demo.ftproj")));
    QVERIFY(copy.saveProject(proj));
    before = copy.project()->points(Model::Target);
    clipsBefore = copy.project()->timeline().clips.size();
  }
  QVERIFY(!QFileInfo::exists(proj + ".autosave"));

  QProcess child;
  child.setProcessChannelMode(QProcess::ForwardedErrorChannel);
  child.start(QCoreApplication::applicationFilePath(), {"--autosave-child", "--autosave-interval-ms", "50", proj});
  QVERIFY(child.waitForStarted());
  QByteArray out;
  QElapsedTimer clock;
  clock.start();
  while (!out.contains("autosaved\n") && clock.elapsed() < 60000 && child.state() == QProcess::Running)
    if (child.waitForReadyRead(1000)) out += child.readAllStandardOutput();
  QVERIFY2(out.contains("autosaved\n"), out.constData());
  // The child keeps editing and autosaving every few ms: the kill lands at
  // any moment, often inside a write.
  QTest::qWait(300);
  child.kill();  // SIGKILL
  QVERIFY(child.waitForFinished(10000));
  QCOMPARE(child.exitStatus(), QProcess::CrashExit);
  QVERIFY(QFileInfo::exists(proj + ".autosave"));

  // Prompts stay on: --recover must take the autosave without asking. A
  // dialog that shows up anyway is closed after a while and fails the test.
  MainWindow again;
  bool asked = false;
  QTimer watchdog;
  watchdog.setInterval(200);
  QObject::connect(&watchdog, &QTimer::timeout, [&] {
    if (QWidget* d = QApplication::activeModalWidget()) {
      asked = true;
      d->close();
    }
  });
  watchdog.start();
  again.start(parseStartupOptions({"FaceTransfer", "--recover", proj}));
  const Project& pr = *again.project();
  QTRY_VERIFY_WITH_TIMEOUT(pr.isModified(), 10000);  // recovered work is unsaved work
  watchdog.stop();
  QVERIFY2(!asked, "a dialog appeared although --recover was given");
  again.setPromptsEnabled(false);
  PointArray expected = before;
  expected[killtest::kPoint] = before[killtest::kPoint] + killtest::kVertexOffset;
  QCOMPARE(pr.points(Model::Target), expected);
  QCOMPARE(pr.timeline().clips.size(), clipsBefore + 1);
  const ft::Clip& c = pr.timeline().clips.back();
  QCOMPARE(QString::fromStdString(c.pose), QString(killtest::kPose));
  QCOMPARE(c.start, killtest::kStart);
  QCOMPARE(c.end, killtest::kEnd);
  // The weight flips between two values while the child autosaves: either is
  // a state the user had, anything else would be a torn save.
  QVERIFY2(c.weight == 0.5 || c.weight == 0.75, qPrintable(QString::number(c.weight)));
  QCOMPARE(pr.projectFile(), QFileInfo(proj).absoluteFilePath());
  // Whatever the killed process left behind neither stops the next autosave
  // nor stays: that write clears the dead writer's temporary.
  QVERIFY(again.autosaveNow());
  QCOMPARE(QDir(dir.path()).entryList({"*.tmp-*"}, QDir::Files | QDir::Hidden), QStringList());
  QVERIFY(again.saveProject(proj));
  QVERIFY(!QFileInfo::exists(proj + ".autosave"));
}

void GuiTest::sideBySideImage() {
  // Neutral pose, front view, regions and landmarks on: compare to the baseline.
  w_->selectPose(-1);
  w_->setTime(0);
  w_->setShowRegions(true);
  w_->landmarkPanel()->setModel(Model::Base);
  w_->landmarkPanel()->setCurrent(2 + ft::lm::NoseTip);
  w_->view(Model::Base)->setPreset(MeshView::Preset::Front);
  w_->setCamerasLinked(true);
  const QImage img = w_->renderViews();
  QVERIFY(!img.isNull());
  const QString name = QStringLiteral("side_by_side_%1.png").arg(data_.name);
  const QString outDir = QStringLiteral(FT_GUI_BINARY_DIR "/baselines");
  QDir().mkpath(outDir);
  QVERIFY(img.save(outDir + "/" + name));
  const QString basePath = QStringLiteral(FT_SOURCE_DIR "/tests/gui/baselines/") + name;
  if (!QFileInfo::exists(basePath)) {
    qWarning("no baseline %s: wrote %s/%s, look at it and commit it", qPrintable(basePath),
             qPrintable(outDir), qPrintable(name));
    return;
  }
  const QImage ref = QImage(basePath).convertToFormat(QImage::Format_RGB888);
  QCOMPARE(ref.size(), img.size());
  double sum = 0;
  for (int y = 0; y < img.height(); ++y) {
    const uchar* a = img.constScanLine(y);
    const uchar* b = ref.constScanLine(y);
    for (int x = 0; x < img.width() * 3; ++x) sum += std::abs(int(a[x]) - int(b[x]));
  }
  const double mad = sum / (double(img.width()) * img.height() * 3);
  qInfo("mean absolute pixel difference: %.3f", mad);
  QVERIFY2(mad < 3.0, qPrintable(QString("mean absolute difference %1 >= 3").arg(mad)));
}

void GuiTest::aboutShowsVersion() {
  // main() sets the application version to the build's version string.
  QVERIFY2(w_->aboutText().contains(QCoreApplication::applicationVersion()), qPrintable(w_->aboutText()));
  QVERIFY(w_->aboutText().contains(QString::fromLatin1(qVersion())));
}

void GuiTest::demoProjectFromBuildTree() {
  // <build>/bin/../share/facetransfer leads to the source's data/, as
  // /usr/bin/../share/facetransfer does when installed.
  const QString demo = demoProject();
  QVERIFY2(!demo.isEmpty(), qPrintable(QCoreApplication::applicationDirPath()));
  QCOMPARE(QFileInfo(demo).canonicalFilePath(),
           QFileInfo(QStringLiteral(FT_SOURCE_DIR "/data/demo.ftproj")).canonicalFilePath());
  QVERIFY(isShippedFile(QStringLiteral(FT_SOURCE_DIR "/data/demo/base/neutral.obj")));
  QVERIFY(!isShippedFile(tmp_.filePath("mine.ftproj")));
  MainWindow m;
  m.setPromptsEnabled(false);
  QVERIFY(m.openDemoProject());
  QVERIFY(m.project()->base() && m.project()->target());
  // Its autosave goes to the user's data folder, never beside the shipped file.
  const QString autosave = m.autosavePath();
  QVERIFY2(autosave.startsWith(QStandardPaths::writableLocation(QStandardPaths::AppLocalDataLocation)),
           qPrintable(autosave));
  QVERIFY(!isShippedFile(autosave));
}

void GuiTest::narrowEyesReportTheLidScale() {
  // The MediaPipe canonical face's lids are 0.65 of the ICT base's gap: the
  // setup resizes their motion (eyelid_closure.cpp) and says so.
  const QString shared = QStringLiteral(FT_SOURCE_DIR "/../shared/data");
  const QString ict = shared + "/ict/base", mp = shared + "/other/mediapipe_face";
  if (!QFileInfo::exists(ict + "/neutral.obj") || !QFileInfo::exists(mp + "/canonical_face_model.obj"))
    QSKIP("../shared/data/ict or ../shared/data/other/mediapipe_face is absent: the lid-scale report is not checked");
  MainWindow m;
  m.setPromptsEnabled(false);
  QVERIFY(m.openBase(ict + "/neutral.obj", ict + "/shapes"));
  QVERIFY(m.openTarget(mp + "/canonical_face_model.obj"));
  m.project()->setPoints(Model::Base, toPoints(ft::readLandmarks((ict + "/landmarks.json").toStdString(),
                                                                  m.project()->base()->neutral)));
  m.project()->setPoints(Model::Target, toPoints(ft::readLandmarks((mp + "/landmarks.json").toStdString(),
                                                                    *m.project()->target())));
  QVERIFY(m.computeSetupBlocking());
  const auto lids = m.project()->setup()->lidScales();
  QVERIFY2(lids[0] < 0.85 && lids[1] < 0.85, qPrintable(QStringLiteral("%1 %2").arg(lids[0]).arg(lids[1])));
  const QString msg = m.statusBar()->currentMessage();
  QVERIFY2(msg.contains(QStringLiteral("lids' motion scaled by %1 (right)").arg(lids[0], 0, 'f', 2)), qPrintable(msg));
  m.project()->setModified(false);
}

namespace {

ft::Points blend(const ft::Points& neutral, const ft::Points& pose, double w) {
  ft::Points out(neutral.size());
  for (size_t i = 0; i < out.size(); ++i) out[i] = neutral[i] + w * (pose[i] - neutral[i]);
  return out;
}

bool scalarBarVisible(MeshView* v) {
  vtkActor2DCollection* actors = v->renderer()->GetActors2D();
  actors->InitTraversal();
  while (vtkActor2D* a = actors->GetNextActor2D())
    if (vtkScalarBarActor::SafeDownCast(a) && a->GetVisibility()) return true;
  return false;
}

QString heatmapStatus(MainWindow& m) {
  auto* label = m.statusBar()->findChild<QLabel*>(QStringLiteral("heatmapStatus"));
  return label ? label->text() : QStringLiteral("<no heatmapStatus label>");
}

}  // namespace

void GuiTest::errorHeatmapMatchesEval() {
  const QString demo = QStringLiteral(FT_SOURCE_DIR "/data/demo");
  MainWindow m;
  QVERIFY(openDemo(m));
  const Project& pr = *m.project();
  const int pose = pr.base()->poseIndex("jawOpen");
  QVERIFY(pose >= 0);
  m.selectPose(pose);
  QVERIFY2(!m.errorHeatmapAction()->isEnabled(), "the heatmap is offered without a ground truth");

  QVERIFY(m.loadGroundTruth(demo + "/target"));
  QVERIFY(m.errorHeatmapAction()->isEnabled());
  const double w = 0.6;
  m.setPoseWeight(w);
  m.setShowErrorHeatmap(true);
  MeshView* view = m.view(Model::Target);
  QVERIFY(view->showsErrorHeatmap());
  QVERIFY(scalarBarVisible(view));

  // The errors in the view against the truth scaled like the preview.
  const ft::EvalCase c = ft::loadEvalCase((demo + "/target").toStdString());
  const ft::Points& neutral = pr.target()->positions;
  const auto& tp = pr.transferredPoses();
  const ft::Points truthW = blend(c.neutral, c.truth("jawOpen"), w);
  ft::Points predW(neutral.size());
  for (size_t i = 0; i < neutral.size(); ++i) predW[i] = neutral[i] + w * tp[size_t(pose)][i];
  const std::vector<double> expect = ft::vertexErrors(c, truthW, predW);
  vtkPointData* pd = view->polyData()->GetPointData();
  vtkDataArray* err = pd->GetArray("error");
  QVERIFY2(err, "no \"error\" array on the target view");
  QCOMPARE(size_t(err->GetNumberOfTuples()), expect.size());
  double worst = 0, top = 0;
  size_t topVertex = 0;
  for (size_t i = 0; i < expect.size(); ++i) {
    worst = std::max(worst, std::abs(err->GetTuple1(vtkIdType(i)) - expect[i]));
    if (expect[i] > top) top = expect[i], topVertex = i;
  }
  QVERIFY2(worst < 1e-9, qPrintable(QString("largest difference %1").arg(worst)));
  QVERIFY(top > 0);

  // Colours: grey off the mask, the colour bar's top where the error is largest.
  auto* colors = vtkUnsignedCharArray::SafeDownCast(pd->GetScalars());
  QVERIFY(colors && QString(colors->GetName()) == "error_colors");
  int greyOff = 0, greyOn = 0, masked = 0;
  for (size_t i = 0; i < expect.size(); ++i) {
    const unsigned char* rgb = colors->GetPointer(vtkIdType(3 * i));
    const bool grey = rgb[0] == 200 && rgb[1] == 200 && rgb[2] == 200;
    if (c.mask[i]) ++masked, greyOn += grey;
    else greyOff += grey;
  }
  QCOMPARE(greyOff, int(expect.size()) - masked);
  QCOMPARE(greyOn, 0);
  QVERIFY(top >= m.errorHeatmapScale());  // jawOpen's worst vertex is beyond the 95th percentile
  const unsigned char* hot = colors->GetPointer(vtkIdType(3 * topVertex));
  QVERIFY2(hot[0] > 180 && hot[1] < 60 && hot[2] < 60, qPrintable(QString("%1 %2 %3").arg(hot[0]).arg(hot[1]).arg(hot[2])));

  // E_rel in the status bar is lib's evaluate() of the transfer at weight 1.
  std::map<std::string, ft::Points> preds;
  for (const auto& e : c.expressions) {
    const int k = pr.base()->poseIndex(e);
    QVERIFY(k >= 0);
    ft::Points p(neutral.size());
    for (size_t i = 0; i < p.size(); ++i) p[i] = neutral[i] + tp[size_t(k)][i];
    preds[e] = p;
  }
  const ft::EvalResult r = ft::evaluate(c, preds);
  double eRel = -1;
  for (const auto& row : r.rows)
    if (row.expression == "jawOpen") eRel = row.eRel;
  const QString want = QStringLiteral("E_rel %1").arg(eRel, 0, 'f', 3);
  QVERIFY2(heatmapStatus(m).contains(want), qPrintable(heatmapStatus(m) + " lacks " + want));
  // The colour scale is the CLI's default: the pooled 95th percentile.
  QVERIFY(std::abs(m.errorHeatmapScale() - r.pooled.p95Abs) < 1e-9 * r.pooled.p95Abs);

  // The weight scales the errors, not E_rel.
  m.setPoseWeight(1.0);
  err = view->polyData()->GetPointData()->GetArray("error");
  QVERIFY(err);
  QVERIFY(std::abs(err->GetTuple1(vtkIdType(topVertex)) - top / w) < 1e-6 * top);
  QVERIFY2(heatmapStatus(m).contains(want), qPrintable(heatmapStatus(m)));

  // Scrubbing the timeline is not a pose preview: no truth, no heatmap.
  m.setTime(0.5);
  QVERIFY(!m.errorHeatmapAction()->isEnabled());
  QVERIFY(!view->showsErrorHeatmap());
  QVERIFY(!view->polyData()->GetPointData()->GetArray("error"));
  QVERIFY(!scalarBarVisible(view));
  QVERIFY(heatmapStatus(m).isEmpty());
  m.selectPose(-1);
  m.selectPose(pose);
  QVERIFY(view->showsErrorHeatmap());

  // The truth folder is saved with the project, relative, and comes back.
  const QString file = tmp_.filePath("heat/with_truth.ftproj");
  QDir().mkpath(tmp_.filePath("heat"));
  QVERIFY(m.saveProject(file));
  QFile f(file);
  QVERIFY(f.open(QIODevice::ReadOnly));
  const auto j = nlohmann::json::parse(f.readAll().toStdString());
  const std::string truth = j["target"].value("truth", "");
  QVERIFY2(!truth.empty() && truth[0] != '/', truth.c_str());
  MainWindow other;
  other.setPromptsEnabled(false);
  QVERIFY(other.openProject(file));
  QVERIFY(other.project()->groundTruth());
  QCOMPARE(QFileInfo(other.project()->truthDir()).canonicalFilePath(), QFileInfo(demo + "/target").canonicalFilePath());
  m.project()->setModified(false);
}

void GuiTest::errorHeatmapWithoutMask() {
  // Only jawOpen has a truth and there is no face_mask.txt: every vertex is
  // scored, and other poses offer no heatmap.
  const QString demo = QStringLiteral(FT_SOURCE_DIR "/data/demo");
  const QString dir = tmp_.filePath("truth_jaw");
  QVERIFY(QDir().mkpath(dir + "/truth"));
  QVERIFY(QFile::copy(demo + "/target/truth/jawOpen.obj", dir + "/truth/jawOpen.obj"));
  MainWindow m;
  QVERIFY(openDemo(m));
  QVERIFY(m.loadGroundTruth(dir));
  const Project& pr = *m.project();
  m.errorHeatmapAction()->setChecked(true);
  m.selectPose(pr.base()->poseIndex("eyeBlink_L"));
  QVERIFY(!m.errorHeatmapAction()->isEnabled());
  QVERIFY(!m.view(Model::Target)->showsErrorHeatmap());
  m.selectPose(pr.base()->poseIndex("jawOpen"));
  QVERIFY(m.errorHeatmapAction()->isEnabled());
  QVERIFY(m.view(Model::Target)->showsErrorHeatmap());
  auto* colors = vtkUnsignedCharArray::SafeDownCast(m.view(Model::Target)->polyData()->GetPointData()->GetScalars());
  QVERIFY(colors);
  for (vtkIdType i = 0; i < colors->GetNumberOfTuples(); ++i) {
    const unsigned char* rgb = colors->GetPointer(3 * i);
    QVERIFY2(!(rgb[0] == 200 && rgb[1] == 200 && rgb[2] == 200), "a vertex left unscored without a mask");
  }
  // A folder whose neutral.obj is another mesh is refused.
  QVERIFY(QFile::copy(demo + "/target_coarse/neutral.obj", dir + "/neutral.obj"));
  QVERIFY(!m.loadGroundTruth(dir));
  QVERIFY(m.project()->groundTruth());  // the refusal kept the truth that was loaded
  // Another target drops the truth: it described the old one.
  QVERIFY(m.openTarget(demo + "/target_coarse/neutral.obj"));
  QVERIFY(!m.project()->groundTruth());
  QVERIFY(m.project()->truthDir().isEmpty());
  QVERIFY(!m.errorHeatmapAction()->isEnabled());
  QVERIFY(!m.view(Model::Target)->showsErrorHeatmap());
  m.project()->setModified(false);
}

void GuiTest::cleanupTestCase() {
  delete w_;
  w_ = nullptr;
}

// `ft_gui_tests --autosave-child [app options] PROJECT`: the app as
// FaceTransfer starts it, then the edits of autosaveSurvivesKill9 through the
// undo stack; prints "autosaved" once the autosave holds them, then goes on
// editing and autosaving until it is killed.
int autosaveChild(const QStringList& args) {
  const StartupOptions o = parseStartupOptions(QStringList{"FaceTransfer"} + args.mid(2));
  if (!o.error.isEmpty()) return 2;
  MainWindow w;
  w.setPromptsEnabled(false);
  w.show();
  w.start(o);
  Project* pr = w.project();
  if (!pr->target()) return 3;
  const int vertex = pr->points(Model::Target)[killtest::kPoint] + killtest::kVertexOffset;
  pr->undoStack()->push(new SetPointCommand(pr, Model::Target, killtest::kPoint, vertex));
  w.addClip(QString(killtest::kPose), killtest::kStart, killtest::kEnd);
  auto setWeight = [pr](double weight) {
    ft::Timeline t = pr->timeline();
    t.clips.back().weight = weight;
    pr->undoStack()->push(new TimelineCommand(pr, pr->timeline(), t, QStringLiteral("weight")));
  };
  setWeight(0.5);
  // Wait for the app's own timer-driven autosave, not a call from here.
  const QString autosave = w.autosavePath();
  if (!QTest::qWaitFor([&] { return QFileInfo::exists(autosave); }, 30000)) return 4;
  std::fputs("autosaved\n", stdout);
  std::fflush(stdout);
  QTimer churn;
  churn.setInterval(5);
  bool flip = false;
  QObject::connect(&churn, &QTimer::timeout, [&] {
    setWeight((flip = !flip) ? 0.75 : 0.5);
    w.autosaveNow();
  });
  churn.start();
  return QApplication::exec();
}

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QStandardPaths::setTestModeEnabled(true);  // keep per-user autosave and recent files out of $HOME
  QApplication app(argc, argv);
  QApplication::setOrganizationName(QStringLiteral("FaceTransferTest"));
  QApplication::setApplicationName(QStringLiteral("FaceTransferTest"));
  QApplication::setApplicationVersion(QStringLiteral("0.0.0+gtest"));
  if (argc > 1 && QByteArray(argv[1]) == "--autosave-child") return autosaveChild(QApplication::arguments());
  GuiTest t;
  return QTest::qExec(&t, argc, argv);
}

#include "gui_test.moc"
