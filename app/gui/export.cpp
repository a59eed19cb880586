#include "export.h"

#include "facetransfer/error.h"
#include "facetransfer/gltf_io.h"
#include "facetransfer/io.h"
#include "facetransfer/point_cache.h"

#include <QApplication>
#include <QEventLoop>
#include <QFutureWatcher>
#include <QTimer>
#include <QtConcurrent>
#include <algorithm>
#include <atomic>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLineEdit>
#include <QMessageBox>
#include <QProgressDialog>
#include <QPushButton>
#include <QSpinBox>
#include <cmath>

namespace ftgui {

ExportSource exportSource(const Project& project) {
  if (!project.target() || !project.setup() || project.transferredPoses().empty())
    throw ft::InputError("<project>", "compute the transfer setup (Apply) before exporting");
  ExportSource s;
  s.target = project.targetShared();
  s.names = project.poseNames();
  s.ownPoses = size_t(project.keyPoseStart());
  s.poses = project.transferredShared();
  s.timeline = project.timeline();
  return s;
}

void exportGlb(const ExportSource& s, const QString& path) {
  const ft::Mesh& target = *s.target;
  ft::WeightsAnimation anim;
  const bool animated = !s.timeline.clips.empty();
  if (animated) {
    const ft::WeightTrack track = ft::sampleTimeline(s.timeline, s.names);
    anim.times = track.times;
    anim.weights = track.weights;
    anim.step = track.step;
  }
  ft::writeGltf(path.toStdString(), target, target.positions, s.names, *s.poses, animated ? &anim : nullptr);
}

size_t exportObjSequence(const ExportSource& s, const QString& dir, int firstFrame, int lastFrame,
                         const ft::ObjSequenceOptions& options, const ft::ProgressFn& progress) {
  if (lastFrame < firstFrame) throw ft::InputError(dir.toStdString(), "the frame range is empty");
  QDir().mkpath(dir);
  const ft::Mesh& target = *s.target;
  const size_t count = size_t(lastFrame - firstFrame + 1);
  ft::ObjSequenceOptions o = options;
  o.startFrame = firstFrame;
  ft::writeObjSequence(
      dir.toStdString(), target, count,
      [&](size_t i, ft::Points& out) {
        const auto w = s.timeline.weightsAt(double(firstFrame + int(i)) / o.fps, s.names);
        ft::evaluateFrame(target.positions, *s.poses, w, out);
      },
      o, progress);
  return count;
}

size_t exportPointCache(const ExportSource& s, const QString& path, PointCacheFormat format, int firstFrame,
                        int lastFrame, double fps, const ft::ProgressFn& progress) {
  if (lastFrame < firstFrame) throw ft::InputError(path.toStdString(), "the frame range is empty");
  if (!(fps > 0)) throw ft::InputError(path.toStdString(), "the frame rate must be positive");
  const ft::Mesh& target = *s.target;
  const size_t count = size_t(lastFrame - firstFrame + 1);
  const auto frame = [&](size_t i, ft::Points& out) {
    const auto w = s.timeline.weightsAt(double(firstFrame + int(i)) / fps, s.names);
    ft::evaluateFrame(target.positions, *s.poses, w, out);
  };
  if (format == PointCacheFormat::Pc2) {
    ft::writePc2(path.toStdString(), target.vertexCount(), count, frame, firstFrame, 1.0, progress);
  } else {
    std::vector<double> times(count);
    for (size_t i = 0; i < count; ++i) times[i] = double(firstFrame + int(i)) / fps;
    ft::writeMdd(path.toStdString(), target.vertexCount(), times, frame, progress);
  }
  return count;
}

size_t exportPoseObjs(const ExportSource& s, const QString& dir, const ft::ProgressFn& progress) {
  QDir().mkpath(dir);
  const ft::Mesh& target = *s.target;
  // The frames of an imported OBJ sequence are an animation's keys, not poses.
  const size_t n = std::min(s.ownPoses, s.names.size());
  ft::Points p(target.vertexCount());
  for (size_t i = 0; i < n; ++i) {
    ft::report(progress, "poses", double(i) / n);
    for (size_t v = 0; v < p.size(); ++v) p[v] = target.positions[v] + (*s.poses)[i][v];
    ft::writeObj(QDir(dir).filePath(QString::fromStdString(s.names[i]) + ".obj").toStdString(), target, p,
                 "# FaceTransfer pose " + s.names[i]);
  }
  ft::report(progress, "poses", 1);
  return n;
}

void exportGlb(const Project& project, const QString& path) { exportGlb(exportSource(project), path); }

size_t exportObjSequence(const Project& project, const QString& dir, int firstFrame, int lastFrame,
                         const ft::ObjSequenceOptions& options, const ft::ProgressFn& progress) {
  return exportObjSequence(exportSource(project), dir, firstFrame, lastFrame, options, progress);
}

size_t exportPointCache(const Project& project, const QString& path, PointCacheFormat format, int firstFrame,
                        int lastFrame, double fps, const ft::ProgressFn& progress) {
  return exportPointCache(exportSource(project), path, format, firstFrame, lastFrame, fps, progress);
}

size_t exportPoseObjs(const Project& project, const QString& dir, const ft::ProgressFn& progress) {
  return exportPoseObjs(exportSource(project), dir, progress);
}

ExportDialog::ExportDialog(Project* project, QWidget* parent) : QDialog(parent), project_(project) {
  setWindowTitle(tr("Export target animation"));
  auto* form = new QFormLayout(this);
  kind_ = new QComboBox;
  kind_->setObjectName(QStringLiteral("exportKind"));
  // Appended, not inserted: the index is the kind everywhere below.
  kind_->addItems({tr("glTF binary (.glb): morph targets + timeline"), tr("OBJ sequence"),
                   tr("One OBJ per pose"), tr("PC2 point cache (.pc2)"), tr("MDD point cache (.mdd)")});
  form->addRow(tr("Format"), kind_);
  auto* row = new QHBoxLayout;
  path_ = new QLineEdit;
  path_->setObjectName(QStringLiteral("exportPath"));
  auto* browse = new QPushButton(tr("Browse…"));
  row->addWidget(path_);
  row->addWidget(browse);
  form->addRow(tr("File / folder"), row);
  const double fps = project->timeline().fps;
  const int lastFrame = int(std::ceil(project->timeline().duration() * fps));
  first_ = new QSpinBox;
  first_->setObjectName(QStringLiteral("exportFirst"));
  first_->setRange(0, 1000000);
  last_ = new QSpinBox;
  last_->setObjectName(QStringLiteral("exportLast"));
  last_->setRange(0, 1000000);
  last_->setValue(lastFrame);
  fps_ = new QDoubleSpinBox;
  fps_->setObjectName(QStringLiteral("exportFps"));
  fps_->setRange(1, 240);
  fps_->setValue(fps);
  name_ = new QLineEdit(QStringLiteral("frame"));
  name_->setObjectName(QStringLiteral("exportName"));
  padding_ = new QSpinBox;
  padding_->setRange(1, 8);
  padding_->setValue(4);
  form->addRow(tr("First frame"), first_);
  form->addRow(tr("Last frame"), last_);
  form->addRow(tr("Frames per second"), fps_);
  form->addRow(tr("Name (<name>_<frame>.obj)"), name_);
  form->addRow(tr("Frame number digits"), padding_);
  auto* box = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
  box->button(QDialogButtonBox::Ok)->setText(tr("Export"));
  box->button(QDialogButtonBox::Ok)->setObjectName(QStringLiteral("exportButton"));
  form->addRow(box);
  connect(box, &QDialogButtonBox::accepted, this, &ExportDialog::run);
  connect(box, &QDialogButtonBox::rejected, this, &QDialog::reject);
  connect(browse, &QPushButton::clicked, this, &ExportDialog::browse);
  connect(kind_, QOverload<int>::of(&QComboBox::currentIndexChanged), this, &ExportDialog::updateEnabled);
  updateEnabled();
}

bool ExportDialog::isFileKind() const {
  const int k = kind_->currentIndex();
  return k == 0 || k == 3 || k == 4;
}

void ExportDialog::updateEnabled() {
  const int k = kind_->currentIndex();
  const bool framed = k == 1 || k == 3 || k == 4;
  for (QWidget* w : {static_cast<QWidget*>(first_), static_cast<QWidget*>(last_), static_cast<QWidget*>(fps_)})
    w->setEnabled(framed);
  name_->setEnabled(k == 1);
  padding_->setEnabled(k == 1);
}

void ExportDialog::browse() {
  QString p;
  static const char* const filters[] = {"glTF binary (*.glb)", "", "", "PC2 point cache (*.pc2)",
                                        "MDD point cache (*.mdd)"};
  if (isFileKind())
    p = QFileDialog::getSaveFileName(this, tr("Export file"), path_->text(), tr(filters[kind_->currentIndex()]),
                                     nullptr, QFileDialog::DontConfirmOverwrite);
  else
    p = QFileDialog::getExistingDirectory(this, tr("Export folder"), path_->text());
  if (!p.isEmpty()) path_->setText(p);
}

void ExportDialog::run() {
  const QString path = path_->text().trimmed();
  if (path.isEmpty()) return;
  const int kind = kind_->currentIndex();
  ExportSource source;
  try {
    source = exportSource(*project_);
  } catch (const std::exception& e) {
    QMessageBox::critical(this, tr("Export failed"), QString::fromStdString(e.what()));
    return;
  }
  ft::ObjSequenceOptions seq;
  seq.name = name_->text().toStdString();
  seq.padding = padding_->value();
  seq.startFrame = first_->value();
  seq.fps = fps_->value();
  // Ask before replacing anything that is there.
  bool exists = false;
  if (isFileKind()) {
    exists = QFileInfo::exists(path);
  } else if (kind == 1) {
    exists = QFileInfo::exists(QDir(path).filePath(QString::fromStdString(ft::objSequenceFileName(seq, 0))));
  } else if (source.ownPoses > 0) {
    exists = QFileInfo::exists(QDir(path).filePath(QString::fromStdString(source.names[0]) + ".obj"));
  }
  if (exists && QMessageBox::question(this, tr("Overwrite?"),
                                      tr("%1 already holds exported files. Overwrite them?").arg(path)) !=
                    QMessageBox::Yes)
    return;

  // The writing runs on a worker; this thread only shows its progress, so
  // the window keeps repainting and Cancel answers at once (it takes
  // effect between frames: the writer checks it each frame).
  const int first = first_->value(), last = last_->value();
  const double fps = fps_->value();
  auto fraction = std::make_shared<std::atomic<int>>(0);
  auto cancel = std::make_shared<std::atomic<bool>>(false);
  const ft::ProgressFn pf = [fraction, cancel](const std::string&, double f) {
    fraction->store(int(1000 * std::clamp(f, 0.0, 1.0)));
    return !cancel->load();
  };
  QFuture<QString> job = QtConcurrent::run([=]() -> QString {
    try {
      if (kind == 0) exportGlb(source, path);
      else if (kind == 1) exportObjSequence(source, path, first, last, seq, pf);
      else if (kind == 3 || kind == 4)
        exportPointCache(source, path, kind == 3 ? PointCacheFormat::Pc2 : PointCacheFormat::Mdd, first, last, fps, pf);
      else exportPoseObjs(source, path, pf);
    } catch (const ft::Cancelled&) {
      return QStringLiteral("cancelled");
    } catch (const std::exception& e) {
      return QStringLiteral("error:") + QString::fromStdString(e.what());
    }
    return QString();
  });
  QProgressDialog progress(tr("Exporting to %1…").arg(path), tr("Cancel"), 0, kind == 0 ? 0 : 1000, this);
  progress.setObjectName(QStringLiteral("exportProgress"));
  progress.setWindowModality(Qt::WindowModal);
  progress.setMinimumDuration(200);
  progress.setAutoReset(false);
  progress.setAutoClose(false);
  // The glb is written in one go: a busy bar, and nothing to cancel.
  if (kind == 0) progress.setCancelButton(nullptr);
  QFutureWatcher<QString> watcher;
  QEventLoop loop;
  QTimer poll;
  poll.setInterval(50);
  connect(&poll, &QTimer::timeout, this, [&] {
    if (kind != 0) progress.setValue(fraction->load());
    if (progress.wasCanceled()) cancel->store(true);  // Escape cancels too
  });
  connect(&progress, &QProgressDialog::canceled, this, [&] { cancel->store(true); });
  connect(&watcher, &QFutureWatcher<QString>::finished, &loop, &QEventLoop::quit);
  watcher.setFuture(job);
  poll.start();
  if (!job.isFinished()) loop.exec();
  poll.stop();
  progress.close();
  const QString result = job.result();
  if (result == QLatin1String("cancelled")) return;
  if (result.startsWith(QLatin1String("error:"))) {
    QMessageBox::critical(this, tr("Export failed"), result.mid(6));
    return;
  }
  accept();
}

}  // namespace ftgui
