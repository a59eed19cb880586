#include "export.h"

#include "facetransfer/error.h"
#include "facetransfer/gltf_io.h"
#include "facetransfer/io.h"
#include "facetransfer/point_cache.h"

#include <QApplication>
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

namespace {
void requireSetup(const Project& project) {
  if (!project.target() || !project.setup() || project.transferredPoses().empty())
    throw ft::InputError("<project>", "compute the transfer setup (Apply) before exporting");
}
}  // namespace

void exportGlb(const Project& project, const QString& path) {
  requireSetup(project);
  const ft::Mesh& target = *project.target();
  const auto names = project.poseNames();
  ft::WeightsAnimation anim;
  const bool animated = !project.timeline().clips.empty();
  if (animated) {
    const ft::WeightTrack track = ft::sampleTimeline(project.timeline(), names);
    anim.times = track.times;
    anim.weights = track.weights;
    anim.step = track.step;
  }
  ft::writeGltf(path.toStdString(), target, target.positions, names, project.transferredPoses(),
                animated ? &anim : nullptr);
}

size_t exportObjSequence(const Project& project, const QString& dir, int firstFrame, int lastFrame,
                         const ft::ObjSequenceOptions& options, const ft::ProgressFn& progress) {
  requireSetup(project);
  if (lastFrame < firstFrame) throw ft::InputError(dir.toStdString(), "the frame range is empty");
  QDir().mkpath(dir);
  const auto names = project.poseNames();
  const ft::Timeline& tl = project.timeline();
  const ft::Mesh& target = *project.target();
  const auto& poses = project.transferredPoses();
  const size_t count = size_t(lastFrame - firstFrame + 1);
  ft::ObjSequenceOptions o = options;
  o.startFrame = firstFrame;
  ft::writeObjSequence(
      dir.toStdString(), target, count,
      [&](size_t i, ft::Points& out) {
        const auto w = tl.weightsAt(double(firstFrame + int(i)) / o.fps, names);
        ft::evaluateFrame(target.positions, poses, w, out);
      },
      o, progress);
  return count;
}

size_t exportPointCache(const Project& project, const QString& path, PointCacheFormat format, int firstFrame,
                        int lastFrame, double fps, const ft::ProgressFn& progress) {
  requireSetup(project);
  if (lastFrame < firstFrame) throw ft::InputError(path.toStdString(), "the frame range is empty");
  if (!(fps > 0)) throw ft::InputError(path.toStdString(), "the frame rate must be positive");
  const auto names = project.poseNames();
  const ft::Timeline& tl = project.timeline();
  const ft::Mesh& target = *project.target();
  const auto& poses = project.transferredPoses();
  const size_t count = size_t(lastFrame - firstFrame + 1);
  const auto frame = [&](size_t i, ft::Points& out) {
    const auto w = tl.weightsAt(double(firstFrame + int(i)) / fps, names);
    ft::evaluateFrame(target.positions, poses, w, out);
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

size_t exportPoseObjs(const Project& project, const QString& dir, const ft::ProgressFn& progress) {
  requireSetup(project);
  QDir().mkpath(dir);
  const ft::Mesh& target = *project.target();
  auto names = project.poseNames();
  // The frames of an imported OBJ sequence are an animation's keys, not poses.
  names.resize(size_t(project.keyPoseStart()));
  const auto& poses = project.transferredPoses();
  ft::Points p(target.vertexCount());
  for (size_t i = 0; i < names.size(); ++i) {
    ft::report(progress, "poses", double(i) / names.size());
    for (size_t v = 0; v < p.size(); ++v) p[v] = target.positions[v] + poses[i][v];
    ft::writeObj(QDir(dir).filePath(QString::fromStdString(names[i]) + ".obj").toStdString(), target, p,
                 "# FaceTransfer pose " + names[i]);
  }
  ft::report(progress, "poses", 1);
  return names.size();
}

ExportDialog::ExportDialog(Project* project, QWidget* parent) : QDialog(parent), project_(project) {
  setWindowTitle(tr("Export target animation"));
  auto* form = new QFormLayout(this);
  kind_ = new QComboBox;
  // Appended, not inserted: the index is the kind everywhere below.
  kind_->addItems({tr("glTF binary (.glb): morph targets + timeline"), tr("OBJ sequence"),
                   tr("One OBJ per pose"), tr("PC2 point cache (.pc2)"), tr("MDD point cache (.mdd)")});
  form->addRow(tr("Format"), kind_);
  auto* row = new QHBoxLayout;
  path_ = new QLineEdit;
  auto* browse = new QPushButton(tr("Browse…"));
  row->addWidget(path_);
  row->addWidget(browse);
  form->addRow(tr("File / folder"), row);
  const double fps = project->timeline().fps;
  const int lastFrame = int(std::ceil(project->timeline().duration() * fps));
  first_ = new QSpinBox;
  first_->setRange(0, 1000000);
  last_ = new QSpinBox;
  last_->setRange(0, 1000000);
  last_->setValue(lastFrame);
  fps_ = new QDoubleSpinBox;
  fps_->setRange(1, 240);
  fps_->setValue(fps);
  name_ = new QLineEdit(QStringLiteral("frame"));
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
  // Ask before replacing anything that is there.
  bool exists = false;
  if (isFileKind()) {
    exists = QFileInfo::exists(path);
  } else if (kind == 1) {
    ft::ObjSequenceOptions o;
    o.name = name_->text().toStdString();
    o.padding = padding_->value();
    o.startFrame = first_->value();
    exists = QFileInfo::exists(QDir(path).filePath(QString::fromStdString(ft::objSequenceFileName(o, 0))));
  } else if (!project_->poseNames().empty()) {
    exists = QFileInfo::exists(QDir(path).filePath(QString::fromStdString(project_->poseNames()[0]) + ".obj"));
  }
  if (exists && QMessageBox::question(this, tr("Overwrite?"),
                                      tr("%1 already holds exported files. Overwrite them?").arg(path)) !=
                    QMessageBox::Yes)
    return;
  QProgressDialog progress(tr("Exporting…"), tr("Cancel"), 0, 1000, this);
  progress.setWindowModality(Qt::WindowModal);
  progress.setMinimumDuration(200);
  const ft::ProgressFn pf = [&](const std::string&, double f) {
    progress.setValue(int(f * 1000));
    QApplication::processEvents();
    return !progress.wasCanceled();
  };
  try {
    if (kind == 0) {
      exportGlb(*project_, path);
    } else if (kind == 1) {
      ft::ObjSequenceOptions o;
      o.name = name_->text().toStdString();
      o.padding = padding_->value();
      o.fps = fps_->value();
      exportObjSequence(*project_, path, first_->value(), last_->value(), o, pf);
    } else if (kind == 3 || kind == 4) {
      exportPointCache(*project_, path, kind == 3 ? PointCacheFormat::Pc2 : PointCacheFormat::Mdd, first_->value(),
                       last_->value(), fps_->value(), pf);
    } else {
      exportPoseObjs(*project_, path, pf);
    }
  } catch (const ft::Cancelled&) {
    return;
  } catch (const std::exception& e) {
    QMessageBox::critical(this, tr("Export failed"), QString::fromStdString(e.what()));
    return;
  }
  accept();
}

}  // namespace ftgui
