// The main window: the two views side by side, the landmark, pose and
// settings panels, the timeline, menus, the setup worker and autosave.
// Public methods double as the API the GUI tests drive.
#pragma once
#include "mesh_view.h"
#include "project.h"

#include <QFutureWatcher>
#include <QMainWindow>
#include <QTimer>
#include <atomic>
#include <functional>
#include <memory>

class QAction;
class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QTabWidget;
class QLabel;
class QListWidget;
class QMenu;
class QProgressBar;
class QPushButton;
class QSlider;
class QSpinBox;

namespace ftgui {

class LandmarkPanel;
class TimelineWidget;

/// The FaceTransfer command line: `FaceTransfer [--autosave-interval-ms N]
/// [--recover] [project.ftproj]`. The tests start the app through the same.
struct StartupOptions {
  QString project;
  int autosaveIntervalMs = 30000;  ///< periodic autosave; edits autosave after min(3 s, this)
  bool recover = false;            ///< take a newer autosave without asking
  QString error;                   ///< non-empty when the arguments are wrong
};
StartupOptions parseStartupOptions(const QStringList& arguments);

struct SetupResult {
  std::shared_ptr<const ft::TransferSetup> setup;
  std::vector<ft::Points> poses;
  QString error;
  bool cancelled = false;
};

class MainWindow : public QMainWindow {
  Q_OBJECT
public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  Project* project() { return &project_; }
  MeshView* view(Model m) { return views_[int(m)]; }
  LandmarkPanel* landmarkPanel() { return landmarks_; }
  TimelineWidget* timelineWidget() { return timeline_; }

  /// When false, questions take their default (discard, recover, overwrite)
  /// and errors go to stderr instead of dialogs: for tests and scripts.
  void setPromptsEnabled(bool on) { prompts_ = on; }
  // Runs on the worker before each file read; a test holds the read there
  // until the event loop has shown it runs, which no file size can promise.
  void setWorkerGateForTesting(std::function<void()> gate) { workerGate_ = std::move(gate); }

  // === Files (false and a dialog naming the file on error)
  bool openBase(const QString& mesh, const QString& shapesDir);
  bool openTarget(const QString& mesh);
  bool openProject(const QString& file);
  bool saveProject(const QString& file);
  bool importLandmarks(Model m, const QString& file);
  /// Base animations (a Live Link Face CSV, a folder of OBJ frames of the
  /// base); they then appear in the timeline's animation list.
  bool importLiveLink(const QString& csv);
  bool importObjSequence(const QString& dir);
  /// A folder with truth/<pose>.obj (and optionally face_mask.txt) for the target.
  bool loadGroundTruth(const QString& dir);
  /// Opens the demo project shipped in dataDir(); false when it is absent.
  bool openDemoProject();

  /// The Help > About text: name, QCoreApplication::applicationVersion()
  /// (main() sets it to the build's version string), Qt and VTK versions.
  QString aboutText() const;

  // === Setup
  void startSetup();
  void cancelSetup();
  bool setupRunning() const;
  /// Starts the setup and waits for it in a local event loop.
  bool computeSetupBlocking();

  // === Preview and timeline
  void selectPose(int index);
  void setPoseWeight(double w);
  void addClip(const QString& pose, double start, double end);
  /// Puts project()->animations()[animation] on the timeline as one clip
  /// starting at `start` (undoable) and selects it.
  void addAnimationClip(int animation, double start);
  /// Sets the weight of key `key` of pose column `column` of animation clip
  /// `clip` (undoable). False when there is no such key.
  bool setClipKey(int clip, int column, int key, double weight);
  /// Replaces animation clip `clip` by one animation clip per pose it
  /// drives, each with that pose's keys, the same times and trim (undoable),
  /// so each pose can be moved, trimmed or weighted alone.
  bool expandAnimationClip(int clip);
  /// The key editor's choice (pose column, key) on the selected animation clip.
  void selectClipKey(int column, int key);
  void setTime(double t);
  void setPlaying(bool on);
  bool isPlaying() const { return playTimer_.isActive(); }

  // === Views
  void setShowRegions(bool on);
  /// Colours the target by |transferred pose - truth| at the previewed pose
  /// and weight. Available (the action enabled) only in pose preview, with a
  /// setup and a truth for that pose; the E_rel goes to the status bar.
  void setShowErrorHeatmap(bool on);
  QAction* errorHeatmapAction() const { return heatmapAction_; }
  /// The top of the heatmap's colour bar: defaultErrorScale over every pose
  /// that has a truth, at weight 1, so colours compare across poses and a
  /// lower weight looks cooler. 0 when there is nothing to score.
  double errorHeatmapScale();
  void setCamerasLinked(bool on);
  /// The base vertex a target vertex is matched to: of the base triangle
  /// the setup's correspondence gives it, the corner with the largest
  /// barycentric weight. -1 without a setup, for the cluster method (no
  /// correspondence) or an index out of range.
  int matchedBaseVertex(int targetVertex) const;
  /// What the hover highlight shows: the target vertex under the cursor in
  /// the right view and its matched base vertex in the left (-1: none).
  int hoveredTargetVertex() const { return hoverTarget_; }
  int highlightedBaseVertex() const { return views_[0]->highlight(); }
  /// Both views side by side as one image (vtkWindowToImageFilter).
  QImage renderViews();

  /// Applies the command line: autosave interval, project, then (from the
  /// event loop) the recovery check.
  void start(const StartupOptions& options);

  // === Autosave and recovery
  void setAutosaveInterval(int ms);
  QString autosavePath() const;
  bool autosaveNow();
  /// Loads an autosave; the project keeps its file name and stays modified.
  bool recoverAutosave(const QString& path);
  /// On start: offers to recover an autosave newer than the project.
  void checkForRecovery();

signals:
  void setupFinished(bool ok);

protected:
  void closeEvent(QCloseEvent* e) override;

private:
  void buildMenus();
  void buildPanels();
  QWidget* buildSettingsPanel();
  QWidget* buildTimelinePanel();
  void showError(const QString& title, const QString& text);
  /// Runs `work` (reading files, no document access) on a worker while the
  /// event loop goes on without user input; false and the exception's text
  /// in `error` if it threw.
  bool runOnWorker(const QString& what, const std::function<void()>& work, QString* error);
  bool maybeSave();
  QString saveDestination();
  void addRecent(const QString& file);
  void rebuildRecentMenu();
  void updateTitle();
  void onBaseChanged();
  void onTargetChanged();
  void onSetupChanged();
  void onSetupFinished();
  void refreshGlyphs(Model m);
  void onTargetHovered(int vertex);
  void refreshRegions();
  void updatePreview();
  void refreshHeatmap();
  void renderBoth();
  void syncCamera(int from);
  void readSettingsWidgets();
  void writeSettingsWidgets();
  void updateInspector();
  void updateKeyEditor();
  void rebuildPoseList();
  void rebuildAnimationList();
  void editSelectedClip(const std::function<void(ft::Clip&)>& edit, const QString& text);
  void tick();

  Project project_;
  MeshView* views_[2] = {nullptr, nullptr};
  LandmarkPanel* landmarks_ = nullptr;
  TimelineWidget* timeline_ = nullptr;
  QListWidget* poses_ = nullptr;
  QSlider* poseWeight_ = nullptr;
  QLabel* poseWeightLabel_ = nullptr;

  QComboBox* method_ = nullptr;
  QDoubleSpinBox *radius_ = nullptr, *a_ = nullptr, *b_ = nullptr, *p_ = nullptr;
  QSpinBox* smooth_ = nullptr;
  QCheckBox* eyelid_ = nullptr;
  QComboBox* geodesic_ = nullptr;
  QPushButton* apply_ = nullptr;
  QPushButton* cancel_ = nullptr;
  QProgressBar* progress_ = nullptr;

  QLabel* clipPose_ = nullptr;
  QDoubleSpinBox *clipStart_ = nullptr, *clipEnd_ = nullptr, *clipWeight_ = nullptr;
  QDoubleSpinBox *clipEaseIn_ = nullptr, *clipEaseOut_ = nullptr;
  QDoubleSpinBox* fps_ = nullptr;
  QCheckBox* loop_ = nullptr;
  QPushButton* play_ = nullptr;
  QLabel* timeLabel_ = nullptr;
  QMenu* animationMenu_ = nullptr;
  QTabWidget* inspector_ = nullptr;
  QWidget* keysBox_ = nullptr;
  QComboBox* keyPose_ = nullptr;
  QSpinBox* keyIndex_ = nullptr;
  QLabel* keyTime_ = nullptr;
  QDoubleSpinBox* keyWeight_ = nullptr;
  QPushButton* expand_ = nullptr;

  QAction* linkAction_ = nullptr;
  QAction* regionsAction_ = nullptr;
  QAction* heatmapAction_ = nullptr;
  QLabel* heatmapStatus_ = nullptr;
  QLabel* hoverStatus_ = nullptr;
  int hoverTarget_ = -1;
  double heatmapScale_ = -1;  // < 0: to be computed
  QAction* pickAction_ = nullptr;
  QMenu* recentMenu_ = nullptr;

  std::vector<ft::Points> baseDisplacements_;
  enum class Preview { Neutral, Pose, Time } preview_ = Preview::Neutral;
  int pose_ = -1;
  double poseWeightValue_ = 1;
  bool prompts_ = true;
  bool recoverWithoutAsking_ = false;
  bool syncing_ = false;
  bool workerBusy_ = false;
  std::function<void()> workerGate_;
  bool updatingInspector_ = false;

  QTimer playTimer_, autosaveTimer_, autosaveDebounce_, progressPoll_;
  QFutureWatcher<SetupResult> watcher_;
  std::shared_ptr<std::atomic<bool>> cancelFlag_;
  std::shared_ptr<std::atomic<int>> progressValue_;
  std::shared_ptr<const ft::BaseModel> setupBase_;
  std::shared_ptr<const ft::Mesh> setupTarget_;
};

}  // namespace ftgui
