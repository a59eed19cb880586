// Exports of the animated target (no widgets here, so tests call them):
// a .glb with one morph target per pose and the timeline as a weight
// animation, an OBJ sequence, a PC2 or MDD point cache, or one OBJ per pose.
#pragma once
#include "facetransfer/progress.h"
#include "facetransfer/sequence.h"
#include "project.h"

#include <QDialog>
#include <QString>
#include <memory>

class QComboBox;
class QLineEdit;
class QSpinBox;
class QDoubleSpinBox;

namespace ftgui {

/// What an export reads, taken from the document on the UI thread, so that
/// the export itself can run on a worker while the document moves on.
struct ExportSource {
  std::shared_ptr<const ft::Mesh> target;
  std::vector<std::string> names;  ///< every pose, as the timeline indexes them
  size_t ownPoses = 0;             ///< names before the frames of imported OBJ sequences
  std::shared_ptr<const std::vector<ft::Points>> poses;  ///< transferred, one per name
  ft::Timeline timeline;
};
/// \pre project has a target and a computed setup. \throw ft::InputError.
ExportSource exportSource(const Project& project);

/// A .glb with one morph target per pose and the timeline as its animation.
void exportGlb(const ExportSource& source, const QString& path);
/// Frames firstFrame..lastFrame (inclusive) of the timeline at options.fps.
/// \return the number of files written (frames).
size_t exportObjSequence(const ExportSource& source, const QString& dir, int firstFrame, int lastFrame,
                         const ft::ObjSequenceOptions& options, const ft::ProgressFn& progress = {});
enum class PointCacheFormat { Pc2, Mdd };
/// Frames firstFrame..lastFrame of the timeline at `fps` as one point cache
/// (the target is its rest mesh). \return the number of frames.
size_t exportPointCache(const ExportSource& source, const QString& path, PointCacheFormat format, int firstFrame,
                        int lastFrame, double fps, const ft::ProgressFn& progress = {});
/// <dir>/<pose>.obj for every pose of the base (not the frames of an
/// imported OBJ sequence). \return the number of files.
size_t exportPoseObjs(const ExportSource& source, const QString& dir, const ft::ProgressFn& progress = {});

// The same, straight from the document (on the UI thread).
void exportGlb(const Project& project, const QString& path);
size_t exportObjSequence(const Project& project, const QString& dir, int firstFrame, int lastFrame,
                         const ft::ObjSequenceOptions& options, const ft::ProgressFn& progress = {});
size_t exportPointCache(const Project& project, const QString& path, PointCacheFormat format, int firstFrame,
                        int lastFrame, double fps, const ft::ProgressFn& progress = {});
size_t exportPoseObjs(const Project& project, const QString& dir, const ft::ProgressFn& progress = {});

/// File > Export: asks before replacing files, then writes on a worker
/// thread behind a progress dialog whose Cancel stops between frames.
class ExportDialog : public QDialog {
  Q_OBJECT
public:
  ExportDialog(Project* project, QWidget* parent = nullptr);

private:
  void browse();
  void run();
  void updateEnabled();
  bool isFileKind() const;  ///< the path names a file, not a folder

  Project* project_;
  QComboBox* kind_;
  QLineEdit* path_;
  QSpinBox* first_;
  QSpinBox* last_;
  QDoubleSpinBox* fps_;
  QLineEdit* name_;
  QSpinBox* padding_;
};

}  // namespace ftgui
