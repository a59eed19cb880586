// The document of the app: which files make up the base and the target, the
// landmarks of both, the transfer settings and the timeline, and the setup
// computed from them. Views and panels read it and listen to its signals;
// every user edit goes through a command on its undo stack (commands.h).
#pragma once
#include "facetransfer/base_model.h"
#include "facetransfer/eval.h"
#include "facetransfer/landmarks.h"
#include "facetransfer/mesh.h"
#include "facetransfer/timeline.h"
#include "facetransfer/transfer.h"
#include "project_file.h"

#include <QObject>
#include <QString>
#include <QUndoStack>
#include <array>
#include <map>
#include <memory>
#include <vector>

namespace ftgui {

enum class Model { Base = 0, Target = 1 };

/// The 16 points of METHOD.md §1 as the app numbers them: 0 forehead and
/// 1 chin (the scale points), then 2..15 for landmarks 1..14.
constexpr int kPointCount = 2 + ft::kLandmarkCount;
QString pointName(int p);   ///< "forehead", "outer_right_eyebrow", ...
QString pointLabel(int p);  ///< "F", "C", "1".."14" (the glyph label)
QString pointHint(int p);   ///< one line telling where to click

using PointArray = std::array<int, kPointCount>;
PointArray toPoints(const ft::Landmarks& l);
ft::Landmarks fromPoints(const PointArray& p, const std::string& meshName = "");

/// Problems worth a warning before the setup is computed: a right-side
/// landmark on the left of the midline (or the reverse), two on one vertex.
QStringList landmarkWarnings(const PointArray& points, const ft::Points& positions);

class Project : public QObject {
  Q_OBJECT
public:
  explicit Project(QObject* parent = nullptr);

  // === Files (the loaders throw ft::InputError naming the file)
  void loadBase(const QString& path, const QString& shapesDir);
  void loadTarget(const QString& path);
  /// Reads a `facetransfer-project/1` file and the meshes it names.
  void open(const QString& projectFile);
  /// Writes the project atomically; paths relative to the project's folder.
  void save(const QString& projectFile);
  /// The project as JSON with paths relative to `relativeTo` (a folder).
  std::string toJson(const QString& relativeTo) const;
  /// Replaces the document with the JSON; relative paths resolve against `baseDir`.
  void fromJson(const std::string& text, const QString& file, const QString& baseDir);
  void clear();

  const QString& projectFile() const { return projectFile_; }
  void setProjectFile(const QString& f) { projectFile_ = f; }
  const QString& basePath() const { return basePath_; }
  const QString& shapesDir() const { return shapesDir_; }
  const QString& targetPath() const { return targetPath_; }

  // === Models
  const ft::BaseModel* base() const { return base_.get(); }
  const ft::Mesh* target() const { return target_.get(); }
  std::shared_ptr<const ft::BaseModel> baseShared() const { return base_; }
  std::shared_ptr<const ft::Mesh> targetShared() const { return target_; }
  const ft::Mesh* mesh(Model m) const;
  /// Every pose of the base, the frames of imported OBJ sequences included
  /// (what the timeline, the transfer and the exports index by).
  std::vector<std::string> poseNames() const;
  /// Poses from this index on are frames of imported OBJ sequences: key
  /// shapes of an animation, not poses one places by hand.
  int keyPoseStart() const { return keyPoseStart_; }

  // === Base animations (issue 3): each goes on the timeline as one clip
  struct Animation {
    QString name;    ///< the clip's label; unique in the project
    QString kind;    ///< "gltf", "livelink" or "obj_sequence"
    QString source;  ///< the file or folder imported ("" for the base glTF's own)
    double fps = 0;  ///< the rate it was imported at (0 for glTF)
    ft::ClipKeys keys;
  };
  const std::vector<Animation>& animations() const { return animations_; }
  /// A Live Link Face CSV (livelink.h): its channels drive the base's poses
  /// of the same (normalised) names. \return notes for the user: channels
  /// that drive nothing, rotations ignored. \throw ft::InputError naming the
  /// file: no base, unreadable, or no channel matches a pose.
  QStringList importLiveLink(const QString& csv, double fps = 60);
  /// A folder of OBJ frames of the base (obj_sequence.h). Each frame joins
  /// the base as a key pose named after its file ("frame_0001"), and the
  /// animation blends from each frame to the next, so the transfer carries
  /// it exactly (it is linear). With a setup, the new poses are transferred
  /// at once. fps 0: the manifest's, else 30. \throw ft::InputError naming
  /// the folder or frame: no base, a vertex count that differs, a frame
  /// named like a pose, more than kMaxObjSequenceFrames frames.
  QStringList importObjSequence(const QString& dir, double fps = 0);
  static constexpr int kMaxObjSequenceFrames = 1000;

  // === Reading apart from adopting. The read* functions only read files
  // and build data; they touch no document, so a worker may run them while
  // the window stays live. The adopt* members then take the result on the
  // UI thread and announce it. load*, open and import* do both in a row.
  struct GroundTruth {
    ft::EvalCase evalCase;
    std::map<std::string, ft::Points> shapes;
  };
  struct BaseRead {
    std::shared_ptr<const ft::BaseModel> model;
    QString path, shapesDir;             ///< absolute
    std::vector<Animation> animations;  ///< the glTF's own
  };
  static BaseRead readBase(const QString& path, const QString& shapesDir);
  void adoptBase(BaseRead base);
  static std::shared_ptr<const ft::Mesh> readTarget(const QString& path);
  void adoptTarget(std::shared_ptr<const ft::Mesh> mesh, const QString& path);
  /// The whole truth folder, every shape read (a bad file fails here, not
  /// at some later preview). \throw ft::InputError naming the file.
  static std::shared_ptr<const GroundTruth> readGroundTruth(const QString& dir, const ft::Mesh& target);
  void adoptGroundTruth(std::shared_ptr<const GroundTruth> truth, const QString& dir);
  /// An OBJ sequence read against `base`: the base with the frames added as
  /// key poses, and with a setup, those transferred too (appended to `transferred`).
  struct ObjSequenceRead {
    std::shared_ptr<const ft::BaseModel> against, model;
    std::shared_ptr<const std::vector<ft::Points>> transferred;  ///< null without a setup
    Animation animation;
    QStringList notes;
  };
  static ObjSequenceRead readObjSequence(const QString& dir, double fps, std::shared_ptr<const ft::BaseModel> base,
                                         std::shared_ptr<const ft::TransferSetup> setup,
                                         std::shared_ptr<const std::vector<ft::Points>> transferred);
  /// \throw ft::InputError if the base is not the one it was read against.
  QStringList adoptObjSequence(ObjSequenceRead read);
  /// Everything a project file names. Parsed and read in full before any
  /// of it is adopted: a broken file leaves the document as it was.
  struct Contents {
    ProjectFile file;
    QString basePath, shapesDir, targetPath, truthDir;
    std::shared_ptr<const ft::BaseModel> base;
    int keyPoseStart = 0;
    std::vector<Animation> animations;
    std::shared_ptr<const ft::Mesh> target;
    PointArray points[2];
    std::shared_ptr<const GroundTruth> truth;
  };
  /// Relative paths resolve against `baseDir`; `file` names the text in messages.
  static std::shared_ptr<const Contents> readJson(const std::string& text, const QString& file, const QString& baseDir);
  static std::shared_ptr<const Contents> readProjectFile(const QString& projectFile);
  /// Replaces the document by `c`; projectFile() becomes `projectFile`.
  void adopt(const Contents& c, const QString& projectFile);

  // === Landmarks (use SetPointCommand for user edits)
  const PointArray& points(Model m) const { return points_[int(m)]; }
  void setPoint(Model m, int p, int vertex);
  void setPoints(Model m, const PointArray& pts);
  ft::Landmarks landmarks(Model m) const;
  bool landmarksComplete(Model m) const;

  // === Ground truth of the target (optional): truth/<pose>.obj per pose
  /// Reads a folder laid out like an evaluation case (ft::loadTruthFolder)
  /// for the current target. Throws ft::InputError naming the file.
  void loadGroundTruth(const QString& dir);
  void clearGroundTruth();
  /// The folder's mask, expressions and the target's neutral; nullptr when none is loaded.
  const ft::EvalCase* groundTruth() const { return truth_ ? &truth_->evalCase : nullptr; }
  const QString& truthDir() const { return truthDir_; }
  /// The true positions of pose `name` at weight 1; nullptr when the folder has none.
  const ft::Points* truthOf(const std::string& name) const;

  // === Settings, setup and timeline
  const ft::Settings& settings() const { return settings_; }
  void setSettings(const ft::Settings& s);
  const ft::Timeline& timeline() const { return timeline_; }
  /// Replaces the timeline (use TimelineCommand for user edits).
  void setTimeline(const ft::Timeline& t);
  const ft::TransferSetup* setup() const { return setup_.get(); }
  std::shared_ptr<const ft::TransferSetup> setupShared() const { return setup_; }
  /// Target displacements of every base pose (empty until a setup exists).
  const std::vector<ft::Points>& transferredPoses() const { return *transferred_; }
  /// The same, shared: an export on a worker keeps them while the document moves on.
  std::shared_ptr<const std::vector<ft::Points>> transferredShared() const { return transferred_; }
  void setSetup(std::shared_ptr<const ft::TransferSetup> s, std::vector<ft::Points> poses);

  QUndoStack* undoStack() { return &undo_; }
  bool isModified() const { return modified_; }
  void setModified(bool m);

signals:
  void baseChanged();
  void targetChanged();
  void landmarksChanged(ftgui::Model m);
  void timelineChanged();
  void settingsChanged();
  void setupChanged();
  void groundTruthChanged();
  /// Poses were added to the base (an OBJ sequence's frames).
  void posesChanged();
  void animationsChanged();
  void modifiedChanged(bool modified);
  /// Any edit of the document's content (drives the debounced autosave).
  void edited();

private:
  void startAfresh();
  void markEdited();

  QString projectFile_, basePath_, shapesDir_, targetPath_, truthDir_;
  std::shared_ptr<const GroundTruth> truth_;
  std::shared_ptr<const ft::BaseModel> base_;
  std::shared_ptr<const ft::Mesh> target_;
  int keyPoseStart_ = 0;
  std::vector<Animation> animations_;
  PointArray points_[2];
  ft::Settings settings_;
  ft::Timeline timeline_;
  std::shared_ptr<const ft::TransferSetup> setup_;
  std::shared_ptr<const std::vector<ft::Points>> transferred_ = std::make_shared<std::vector<ft::Points>>();
  QUndoStack undo_;
  bool modified_ = false;
};

}  // namespace ftgui
