// How long the UI thread is blocked while the app works on a large target.
// Not a test (timings depend on the machine): a measurement for the README.
//
// Usage: ft_gui_responsiveness [--vertices N] [--frames F] [--out DIR]
//
// It refines the demo target to exactly N vertices (default 50000) by
// splitting edges at their midpoints (the demo's own vertices keep their
// indices, so its landmarks still hold), makes a project of the demo base
// and that target, and drives the real window through: opening the project,
// computing the setup (Apply), scrubbing the timeline ruler, scrubbing the
// pose weight slider, hovering the target, and the export dialog's formats.
// A 5 ms QTimer heartbeat runs throughout; for each step the longest gap
// between two beats is the longest time the UI thread did not answer.
#include "export.h"
#include "main_window.h"
#include "mesh_view.h"
#include "timeline_widget.h"

#include "facetransfer/io.h"
#include "facetransfer/sequence.h"
#include "facetransfer/landmarks.h"

#include <QApplication>
#include <QDialog>
#include <QDir>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QFile>
#include <QLineEdit>
#include <QMessageBox>
#include <QMouseEvent>
#include <QPushButton>
#include <QSlider>
#include <QSpinBox>
#include <QComboBox>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkRenderWindow.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>

namespace {

// === A target of exactly n vertices

using Edge = std::pair<int, int>;
Edge edgeKey(int a, int b) { return a < b ? Edge(a, b) : Edge(b, a); }

// Splits the edges in `split` at their midpoints; a triangle with one, two
// or three split edges becomes two, three or four, so no cracks open.
std::vector<std::array<int, 3>> refine(ft::Points& pos, const std::vector<std::array<int, 3>>& tris,
                                       const std::vector<Edge>& split) {
  std::map<Edge, int> mid;
  for (const Edge& e : split) {
    mid[e] = int(pos.size());
    pos.push_back(0.5 * (pos[size_t(e.first)] + pos[size_t(e.second)]));
  }
  std::vector<std::array<int, 3>> out;
  for (const auto& t : tris) {
    int m[3];
    int count = 0;
    for (int i = 0; i < 3; ++i) {
      const auto it = mid.find(edgeKey(t[size_t(i)], t[size_t((i + 1) % 3)]));
      m[i] = it == mid.end() ? -1 : it->second;
      count += m[i] >= 0;
    }
    if (count == 0) {
      out.push_back(t);
    } else if (count == 3) {
      out.push_back({t[0], m[0], m[2]});
      out.push_back({m[0], t[1], m[1]});
      out.push_back({m[2], m[1], t[2]});
      out.push_back({m[0], m[1], m[2]});
    } else {
      // Rotate so that edge 0 is split and, with two, edge 2 is not.
      int r = 0;
      while (!(m[r] >= 0 && (count == 1 || m[(r + 2) % 3] < 0))) ++r;
      const int v0 = t[size_t(r)], v1 = t[size_t((r + 1) % 3)], v2 = t[size_t((r + 2) % 3)];
      const int m0 = m[r], m1 = m[(r + 1) % 3];
      if (count == 1) {
        out.push_back({v0, m0, v2});
        out.push_back({m0, v1, v2});
      } else {
        out.push_back({m0, v1, m1});
        out.push_back({v0, m0, m1});
        out.push_back({v0, m1, v2});
      }
    }
  }
  return out;
}

std::vector<Edge> edgesInOrder(const std::vector<std::array<int, 3>>& tris) {
  std::vector<Edge> edges;
  std::map<Edge, char> seen;
  for (const auto& t : tris)
    for (int i = 0; i < 3; ++i) {
      const Edge e = edgeKey(t[size_t(i)], t[size_t((i + 1) % 3)]);
      if (seen.emplace(e, 1).second) edges.push_back(e);
    }
  return edges;
}

// Whole 1-to-4 steps while they stay below n, then the first edges (in
// triangle order, so one connected patch) of one more step to land on n.
ft::Mesh refineTo(const ft::Mesh& in, size_t n) {
  ft::Points pos = in.positions;
  std::vector<std::array<int, 3>> tris = ft::triangulate(in).tris;
  for (;;) {
    std::vector<Edge> edges = edgesInOrder(tris);
    if (pos.size() + edges.size() <= n) {
      tris = refine(pos, tris, edges);
      if (pos.size() == n) break;
      continue;
    }
    edges.resize(n - pos.size());
    tris = refine(pos, tris, edges);
    break;
  }
  ft::Mesh m;
  m.name = "refined";
  m.positions = pos;
  for (const auto& t : tris) m.addPolygon({t[0], t[1], t[2]});
  return m;
}

// === The heartbeat

class Heartbeat {
public:
  Heartbeat() {
    timer_.setInterval(5);
    timer_.setTimerType(Qt::PreciseTimer);
    QObject::connect(&timer_, &QTimer::timeout, [this] { beat(); });
  }
  void start() {
    clock_.start();
    last_ = 0;
    maxGap_ = 0;
    long_.clear();
    timer_.start();
  }
  /// The longest gap since start(), in ms (the end counts as a beat).
  double stop() {
    beat();
    timer_.stop();
    return maxGap_;
  }
  /// Gaps longer than 20 ms (a beat held up by work, not the timer's own
  /// 5 ms): their count, how many exceed 100 ms, and their median.
  int blocks() const { return int(long_.size()); }
  int blocksOver(double ms) const { return int(std::count_if(long_.begin(), long_.end(), [&](double g) { return g > ms; })); }
  double medianBlock() const {
    if (long_.empty()) return 0;
    std::vector<double> v = long_;
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
  }

private:
  void beat() {
    const double now = clock_.nsecsElapsed() * 1e-6;
    maxGap_ = std::max(maxGap_, now - last_);
    if (now - last_ > 20) long_.push_back(now - last_);
    last_ = now;
  }
  std::vector<double> long_;
  QTimer timer_;
  QElapsedTimer clock_;
  double last_ = 0, maxGap_ = 0;
};

void waitMs(int ms) {
  QEventLoop loop;
  QTimer::singleShot(ms, &loop, &QEventLoop::quit);
  loop.exec();
}

struct Row {
  QString step;
  double maxGapMs, totalMs;
  QString note;
};

// Runs `work` from the event loop (as a user action would be) with the
// heartbeat on, and waits until `done` holds.
Row measure(const QString& step, const std::function<void()>& work, const std::function<bool()>& done,
            const QString& note = {}) {
  Heartbeat hb;
  QElapsedTimer total;
  hb.start();
  total.start();
  QTimer::singleShot(0, work);
  while (!done()) waitMs(5);
  waitMs(50);  // the renders and repaints the step queued
  const double gap = hb.stop();
  const double ms = total.nsecsElapsed() * 1e-6 - 50;
  std::printf("%-34s longest UI block %7.1f ms | blocks > 20 ms: %3d, median %6.1f ms, > 100 ms: %3d | took %8.1f ms\n",
              qPrintable(step), gap, hb.blocks(), hb.medianBlock(), hb.blocksOver(100), ms);
  std::fflush(stdout);
  return {step, gap, ms, note};
}

// Mouse moves at 60 Hz, as a drag sends them, from a to b in `steps` steps.
void dragAt60Hz(QWidget* w, QPoint a, QPoint b, int steps, Qt::MouseButtons buttons, bool* done) {
  auto* t = new QTimer;
  t->setInterval(16);
  auto k = std::make_shared<int>(0);
  QObject::connect(t, &QTimer::timeout, [=] {
    const QPoint p = a + (b - a) * (*k) / steps;
    QMouseEvent move(QEvent::MouseMove, p, w->mapToGlobal(p), Qt::NoButton, buttons, Qt::NoModifier);
    QApplication::sendEvent(w, &move);
    if (++*k > steps) {
      t->stop();
      t->deleteLater();
      *done = true;
    }
  });
  t->start();
}

}  // namespace

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QStandardPaths::setTestModeEnabled(true);
  QApplication app(argc, argv);
  const QStringList args = QApplication::arguments();
  auto opt = [&](const QString& name, const QString& fallback) {
    const int i = args.indexOf(name);
    return i > 0 && i + 1 < args.size() ? args[i + 1] : fallback;
  };
  const size_t vertices = opt("--vertices", "50000").toULong();
  const int frames = opt("--frames", "120").toInt();
  QTemporaryDir tmp;
  const QString out = opt("--out", tmp.path());
  QDir().mkpath(out);
  // Exports go to a fresh folder: an existing file would stop the run at
  // the dialog's overwrite question.
  const QString exports = QDir(out).filePath("exports");
  QDir(exports).removeRecursively();
  QDir().mkpath(exports);

  // The project: the demo base and the refined demo target, same landmarks.
  const QString demo = QStringLiteral(FT_SOURCE_DIR "/data/demo");
  const ft::Mesh coarse = ft::readMesh((demo + "/target/neutral.obj").toStdString());
  const ft::Mesh target = refineTo(coarse, vertices);
  const QString targetFile = QDir(out).filePath("target_refined.obj");
  ft::writeObj(targetFile.toStdString(), target, target.positions, "# the demo target, edges split to " +
                                                                         std::to_string(vertices) + " vertices");
  nlohmann::json proj;
  {
    QFile f(QStringLiteral(FT_SOURCE_DIR "/data/demo.ftproj"));
    f.open(QIODevice::ReadOnly);
    proj = nlohmann::json::parse(f.readAll().toStdString());
  }
  proj["base"]["mesh"] = (demo + "/base/neutral.obj").toStdString();
  proj["base"]["shapes"] = (demo + "/base/shapes").toStdString();
  proj["target"]["mesh"] = targetFile.toStdString();
  proj["target"].erase("truth");
  const QString projectFile = QDir(out).filePath("responsiveness.ftproj");
  {
    QFile f(projectFile);
    f.open(QIODevice::WriteOnly);
    f.write(QByteArray::fromStdString(proj.dump(2)));
  }
  std::printf("usage: %s [--vertices N] [--frames F] [--out DIR] [--breakdown]\n", argv[0]);
  std::printf("target: %zu vertices, %zu triangles; %d frames exported; Qt %s\n", target.vertexCount(),
              target.polygonCount(), frames, qVersion());

  ftgui::MainWindow w;
  w.setPromptsEnabled(false);
  // A message box (an export error, say) would wait for a click forever:
  // report it and close it, and the run fails.
  bool dialogSeen = false;
  QTimer watchdog;
  watchdog.setInterval(200);
  QObject::connect(&watchdog, &QTimer::timeout, [&] {
    if (auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget())) {
      std::fprintf(stderr, "unexpected dialog: %s\n", qPrintable(box->text()));
      dialogSeen = true;
      box->reject();
    }
  });
  watchdog.start();
  w.setGeometry(0, 0, 1600, 900);
  w.show();
  waitMs(500);
  std::vector<Row> rows;

  bool opened = false;
  rows.push_back(measure("open project (read the meshes)", [&] { opened = w.openProject(projectFile); },
                         [&] { return opened; }));
  if (!w.project()->target() || w.project()->target()->vertexCount() != vertices) return 1;

  bool setupDone = false, setupOk = false;
  QObject::connect(&w, &ftgui::MainWindow::setupFinished, [&](bool ok) {
    setupDone = true;
    setupOk = ok;
  });
  rows.push_back(measure("setup (Apply, registration)", [&] { w.startSetup(); }, [&] { return setupDone; }));
  if (!setupOk) return 1;


  // The demo project's clips, lengthened to `frames` frames for the exports.
  {
    ft::Timeline t = w.project()->timeline();
    const double len = frames / t.fps;
    if (t.duration() < len) {
      ft::Clip c;
      c.pose = w.project()->poseNames()[0];
      c.start = 0;
      c.end = len;
      t.clips.push_back(c);
    }
    w.project()->setTimeline(t);
  }

  // Where a preview step's time goes, each part alone (median of 5).
  auto median = [](const std::function<void(int)>& f) {
    std::vector<double> ms;
    for (int k = 0; k < 5; ++k) {
      QElapsedTimer t;
      t.start();
      f(k);
      ms.push_back(t.nsecsElapsed() * 1e-6);
    }
    std::sort(ms.begin(), ms.end());
    return ms[2];
  };
  {
    ftgui::MeshView* tv = w.view(ftgui::Model::Target);
    ftgui::MeshView* bv = w.view(ftgui::Model::Base);
    const ft::Points neutral = w.project()->target()->positions;
    ft::Points moved = neutral;
    for (auto& p : moved) p *= 1.001;
    ft::Points out;
    const auto names = w.project()->poseNames();
    const auto weights = w.project()->timeline().weightsAt(1.0, names);
    std::printf("  evaluateFrame (target)          %8.1f ms\n", median([&](int) {
      ft::evaluateFrame(neutral, w.project()->transferredPoses(), weights, out);
    }));
    std::printf("  setPositions (target)           %8.1f ms\n", median([&](int k) { tv->setPositions(k % 2 ? moved : neutral); }));
    std::printf("  render (target view)            %8.1f ms\n", median([&](int k) {
      tv->setPositions(k % 2 ? moved : neutral);
      tv->render();
    }));
    std::printf("  render (base view)              %8.1f ms\n", median([&](int) { bv->render(); }));
    std::printf("  multisamples                    %8d\n", tv->renderWindow()->GetMultiSamples());
    std::printf("  pickVertex (target, built)      %8.1f ms\n", median([&](int) { tv->pickVertex(QPoint(tv->width() / 2, tv->height() / 2)); }));
  }
  if (args.contains("--breakdown")) {
    // Showing a new mesh, and opening in its two halves (these replace
    // what the window shows: last).
    ftgui::MeshView* tv = w.view(ftgui::Model::Target);
    const ft::Mesh* mesh = w.project()->target();
    std::printf("  setMesh (target)                %8.1f ms\n", median([&](int) { tv->setMesh(mesh); }));
    std::printf("  setMesh + first render          %8.1f ms\n", median([&](int) {
      tv->setMesh(mesh);
      tv->render();
    }));
    std::printf("  triangulate (target)            %8.1f ms\n", median([&](int) { (void)ft::triangulate(*mesh); }));
    std::printf("  vertexNormals (target)          %8.1f ms\n", median([&](int) {
      (void)ft::vertexNormals(mesh->positions, ft::triangulate(*mesh).tris);
    }));
    std::shared_ptr<const ftgui::Project::Contents> contents;
    std::printf("  read the project (worker part)  %8.1f ms\n", median([&](int) { contents = ftgui::Project::readProjectFile(projectFile); }));
    std::printf("  adopt it (UI part)              %8.1f ms\n", median([&](int) { w.project()->adopt(*contents, projectFile); }));
    std::printf("  adopt + its renders             %8.1f ms\n", median([&](int) {
      w.project()->adopt(*contents, projectFile);
      QCoreApplication::processEvents();
    }));
    std::fflush(stdout);
    w.project()->setModified(false);
    return 0;
  }

  ftgui::TimelineWidget* tl = w.timelineWidget();
  bool scrubbed = false;
  rows.push_back(measure("scrub the timeline (60 moves)", [&] {
    const QPoint a(int(tl->timeToX(0)), 10), b(int(tl->timeToX(4.0)), 10);
    {
      QMouseEvent press(QEvent::MouseButtonPress, a, tl->mapToGlobal(a), Qt::LeftButton, Qt::LeftButton, Qt::NoModifier);
      QApplication::sendEvent(tl, &press);
    }
    dragAt60Hz(tl, a, b, 60, Qt::LeftButton, &scrubbed);
  }, [&] { return scrubbed; }));
  {
    const QPoint b(int(tl->timeToX(4.0)), 10);
    QMouseEvent release(QEvent::MouseButtonRelease, b, tl->mapToGlobal(b), Qt::LeftButton, Qt::NoButton, Qt::NoModifier);
    QApplication::sendEvent(tl, &release);
  }

  auto* slider = w.findChild<QSlider*>();
  bool slid = false;
  w.selectPose(0);
  rows.push_back(measure("pose weight slider (60 steps)", [&] {
    auto* t = new QTimer;
    t->setInterval(16);
    auto k = std::make_shared<int>(0);
    QObject::connect(t, &QTimer::timeout, [=, &slid] {
      slider->setValue(100 - (*k * 100) / 60);
      if (++*k > 60) {
        t->stop();
        t->deleteLater();
        slid = true;
      }
    });
    t->start();
  }, [&] { return slid; }));

  ftgui::MeshView* tv = w.view(ftgui::Model::Target);
  bool hovered = false;
  rows.push_back(measure("hover the target (60 moves)", [&] {
    dragAt60Hz(tv, QPoint(tv->width() / 4, tv->height() / 3), QPoint(3 * tv->width() / 4, 2 * tv->height() / 3), 60,
               Qt::NoButton, &hovered);
  }, [&] { return hovered; }));

  // The export dialog, as the user fills it in and presses Export.
  auto exportWith = [&](int kind, const QString& path, const QString& name) {
    ftgui::ExportDialog d(w.project(), &w);
    d.findChild<QComboBox*>(QStringLiteral("exportKind"))->setCurrentIndex(kind);
    d.findChild<QLineEdit*>(QStringLiteral("exportPath"))->setText(path);
    d.findChild<QSpinBox*>(QStringLiteral("exportFirst"))->setValue(0);
    d.findChild<QSpinBox*>(QStringLiteral("exportLast"))->setValue(frames - 1);
    d.show();
    bool finished = false;
    QObject::connect(&d, &QDialog::finished, [&] { finished = true; });
    const Row r = measure(QStringLiteral("export: %1").arg(name), [&] { d.findChild<QPushButton*>(QStringLiteral("exportButton"))->click(); },
                          [&] { return finished; });
    rows.push_back(r);
  };
  exportWith(0, QDir(exports).filePath("take.glb"), QStringLiteral("glb (%1 frames)").arg(frames));
  exportWith(1, QDir(exports).filePath("objseq"), QStringLiteral("OBJ sequence (%1 frames)").arg(frames));
  exportWith(3, QDir(exports).filePath("take.pc2"), QStringLiteral("PC2 (%1 frames)").arg(frames));
  exportWith(2, QDir(exports).filePath("poses"), QStringLiteral("one OBJ per pose"));

  w.project()->setModified(false);
  return dialogSeen ? 1 : 0;
}
