#include "main_window.h"

#include "commands.h"
#include "data_dir.h"
#include "export.h"
#include "heatmap.h"
#include "landmark_panel.h"
#include "timeline_widget.h"

#include "facetransfer/error.h"
#include "facetransfer/eval.h"
#include "facetransfer/io.h"
#include "facetransfer/sequence.h"

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QCheckBox>
#include <QCloseEvent>
#include <QComboBox>
#include <QCryptographicHash>
#include <QCommandLineParser>
#include <QDateTime>
#include <QDir>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QEventLoop>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressBar>
#include <QProgressDialog>
#include <QPushButton>
#include <QScrollArea>
#include <QSettings>
#include <QSignalBlocker>
#include <QSlider>
#include <QSpinBox>
#include <QTabWidget>
#include <QToolButton>
#include <QSplitter>
#include <QStandardPaths>
#include <QStatusBar>
#include <QToolBar>
#include <QVBoxLayout>
#include <QtConcurrent>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vtkVersion.h>

namespace ftgui {

namespace {
constexpr int kMaxRecent = 8;
const char* const kMeshFilter = "Meshes (*.obj *.ply *.off *.stl *.gltf *.glb);;All files (*)";
const char* const kProjectFilter = "FaceTransfer project (*.ftproj *.json);;All files (*)";

QDoubleSpinBox* spin(double lo, double hi, double step, int decimals, double value) {
  auto* s = new QDoubleSpinBox;
  s->setRange(lo, hi);
  s->setSingleStep(step);
  s->setDecimals(decimals);
  s->setValue(value);
  s->setKeyboardTracking(false);
  return s;
}

ft::Points positionsPlus(const ft::Points& neutral, const ft::Points& d, double w) {
  ft::Points out(neutral.size());
  for (size_t i = 0; i < neutral.size(); ++i) out[i] = neutral[i] + w * d[i];
  return out;
}
}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  resize(1600, 900);
  buildPanels();
  buildMenus();

  connect(&project_, &Project::baseChanged, this, &MainWindow::onBaseChanged);
  connect(&project_, &Project::targetChanged, this, &MainWindow::onTargetChanged);
  connect(&project_, &Project::setupChanged, this, &MainWindow::onSetupChanged);
  connect(&project_, &Project::landmarksChanged, this, [this](Model m) {
    refreshGlyphs(m);
    views_[int(m)]->requestRender();
  });
  connect(&project_, &Project::settingsChanged, this, &MainWindow::writeSettingsWidgets);
  connect(&project_, &Project::timelineChanged, this, [this] {
    updateInspector();
    if (preview_ == Preview::Time) updatePreview();
  });
  connect(&project_, &Project::modifiedChanged, this, &MainWindow::updateTitle);
  connect(&project_, &Project::posesChanged, this, [this] {
    rebuildPoseList();
    updatePreview();
  });
  connect(&project_, &Project::animationsChanged, this, &MainWindow::rebuildAnimationList);
  rebuildAnimationList();
  connect(&project_, &Project::groundTruthChanged, this, [this] {
    heatmapScale_ = -1;
    updatePreview();
  });
  heatmapStatus_ = new QLabel;
  heatmapStatus_->setObjectName(QStringLiteral("heatmapStatus"));
  statusBar()->addPermanentWidget(heatmapStatus_);
  hoverStatus_ = new QLabel;
  hoverStatus_->setObjectName(QStringLiteral("hoverStatus"));
  // A long match description must not widen the window: it is elided to this.
  hoverStatus_->setMaximumWidth(560);
  statusBar()->addPermanentWidget(hoverStatus_);

  // Autosave every 30 s while modified, and shortly after each edit.
  autosaveTimer_.setInterval(30000);
  connect(&autosaveTimer_, &QTimer::timeout, this, [this] {
    if (project_.isModified()) autosaveNow();
  });
  autosaveTimer_.start();
  autosaveDebounce_.setSingleShot(true);
  autosaveDebounce_.setInterval(3000);
  connect(&autosaveDebounce_, &QTimer::timeout, this, [this] {
    if (project_.isModified()) autosaveNow();
  });
  connect(&project_, &Project::edited, &autosaveDebounce_, QOverload<>::of(&QTimer::start));

  connect(&playTimer_, &QTimer::timeout, this, &MainWindow::tick);
  connect(&watcher_, &QFutureWatcher<SetupResult>::finished, this, &MainWindow::onSetupFinished);
  progressPoll_.setInterval(100);
  connect(&progressPoll_, &QTimer::timeout, this, [this] {
    if (progressValue_) progress_->setValue(progressValue_->load());
  });
  updateTitle();
  writeSettingsWidgets();
}

MainWindow::~MainWindow() {
  if (cancelFlag_) cancelFlag_->store(true);
  watcher_.waitForFinished();
}

// === Construction

void MainWindow::buildPanels() {
  // Views side by side, timeline underneath.
  auto* viewsBox = new QWidget;
  auto* viewsLay = new QHBoxLayout(viewsBox);
  viewsLay->setContentsMargins(0, 0, 0, 0);
  viewsLay->setSpacing(2);
  for (int i = 0; i < 2; ++i) {
    views_[i] = new MeshView;
    views_[i]->setObjectName(i == 0 ? QStringLiteral("baseView") : QStringLiteral("targetView"));
    views_[i]->setMinimumSize(200, 200);
    viewsLay->addWidget(views_[i]);
    connect(views_[i], &MeshView::cameraMoved, this, [this, i] { syncCamera(i); });
    connect(views_[i], &MeshView::vertexPicked, this, [this, i](int v) {
      if (!pickAction_->isChecked()) return;
      if (Model(i) != landmarks_->model()) {
        statusBar()->showMessage(tr("Picking is on the %1: switch the model in the Landmarks panel")
                                     .arg(landmarks_->model() == Model::Base ? tr("base") : tr("target")),
                                 4000);
        return;
      }
      landmarks_->place(v);
    });
    connect(views_[i], &MeshView::landmarkDragged, this, [this, i](int point, int v) {
      project_.undoStack()->push(
          new SetPointCommand(&project_, Model(i), point, v, tr("Move %1").arg(pointName(point))));
    });
  }
  views_[1]->setHoverEnabled(true);
  connect(views_[1], &MeshView::vertexHovered, this, &MainWindow::onTargetHovered);
  views_[0]->setTitle(tr("Base"));
  views_[1]->setTitle(tr("Target"));

  auto* split = new QSplitter(Qt::Vertical);
  split->addWidget(viewsBox);
  split->addWidget(buildTimelinePanel());
  split->setStretchFactor(0, 4);
  split->setStretchFactor(1, 1);
  setCentralWidget(split);

  // Landmarks on the left.
  landmarks_ = new LandmarkPanel(&project_);
  auto* lmDock = new QDockWidget(tr("Landmarks"), this);
  lmDock->setObjectName(QStringLiteral("landmarksDock"));
  lmDock->setWidget(landmarks_);
  addDockWidget(Qt::LeftDockWidgetArea, lmDock);
  connect(landmarks_, &LandmarkPanel::currentChanged, this, [this] {
    refreshGlyphs(Model::Base);
    refreshGlyphs(Model::Target);
    renderBoth();
  });
  connect(landmarks_, &LandmarkPanel::modelChanged, this, [this] {
    refreshGlyphs(Model::Base);
    refreshGlyphs(Model::Target);
    renderBoth();
  });

  // Poses and settings on the right.
  auto* right = new QWidget;
  auto* rl = new QVBoxLayout(right);
  auto* posesBox = new QGroupBox(tr("Poses"));
  auto* pl = new QVBoxLayout(posesBox);
  poses_ = new QListWidget;
  poses_->setObjectName(QStringLiteral("poseList"));
  pl->addWidget(poses_);
  auto* wl = new QHBoxLayout;
  wl->addWidget(new QLabel(tr("Weight")));
  poseWeight_ = new QSlider(Qt::Horizontal);
  poseWeight_->setRange(0, 100);
  poseWeight_->setValue(100);
  poseWeightLabel_ = new QLabel(QStringLiteral("1.00"));
  wl->addWidget(poseWeight_);
  wl->addWidget(poseWeightLabel_);
  pl->addLayout(wl);
  connect(poses_, &QListWidget::currentRowChanged, this, [this](int row) {
    pose_ = row;
    preview_ = row >= 0 ? Preview::Pose : Preview::Neutral;
    updatePreview();
  });
  connect(poseWeight_, &QSlider::valueChanged, this, [this](int v) {
    poseWeightValue_ = v / 100.0;
    poseWeightLabel_->setText(QString::number(poseWeightValue_, 'f', 2));
    if (pose_ >= 0) preview_ = Preview::Pose;
    updatePreview();
  });
  rl->addWidget(posesBox, 1);
  rl->addWidget(buildSettingsPanel());
  auto* rightDock = new QDockWidget(tr("Poses & method"), this);
  rightDock->setObjectName(QStringLiteral("posesDock"));
  rightDock->setWidget(right);
  addDockWidget(Qt::RightDockWidgetArea, rightDock);
  resizeDocks({lmDock, rightDock}, {290, 270}, Qt::Horizontal);
}

QWidget* MainWindow::buildSettingsPanel() {
  auto* box = new QGroupBox(tr("Transfer settings"));
  auto* form = new QFormLayout(box);
  method_ = new QComboBox;
  method_->addItem(tr("Registration (dense fit, most accurate)"), int(ft::Method::Registration));
  method_->addItem(tr("Vertex (§4, detail)"), int(ft::Method::Vertex));
  method_->addItem(tr("Cluster (§3, smooth)"), int(ft::Method::Cluster));
  form->addRow(tr("Method"), method_);
  radius_ = spin(0.01, 2, 0.05, 3, 0.35);
  a_ = spin(0, 100, 1, 2, 10);
  b_ = spin(0, 2, 0.05, 3, 0.75);
  p_ = spin(0.5, 20, 0.5, 2, 6);
  form->addRow(tr("Radius r"), radius_);
  form->addRow(tr("Falloff a"), a_);
  form->addRow(tr("Peak b"), b_);
  form->addRow(tr("Power p"), p_);
  smooth_ = new QSpinBox;
  smooth_->setRange(0, 10);
  form->addRow(tr("Smoothing rings"), smooth_);
  eyelid_ = new QCheckBox(tr("Eyelid correction"));
  eyelid_->setToolTip(tr("Size the lids' motion so that a blink closes the target's eyes: vertex method by the "
                         "lid gaps' ratio; registration only where the target's eyes clearly differ from the "
                         "base's (see the setup's notes)"));
  form->addRow(eyelid_);
  geodesic_ = new QComboBox;
  geodesic_->addItem(tr("Fast marching"), int(ft::GeodesicAlgorithm::FastMarching));
  geodesic_->addItem(tr("Exact (CGAL)"), int(ft::GeodesicAlgorithm::Exact));
  geodesic_->addItem(tr("Dijkstra (fast)"), int(ft::GeodesicAlgorithm::Dijkstra));
  form->addRow(tr("Geodesics"), geodesic_);
  auto* row = new QHBoxLayout;
  apply_ = new QPushButton(tr("Apply"));
  apply_->setObjectName(QStringLiteral("applyButton"));
  cancel_ = new QPushButton(tr("Cancel"));
  cancel_->setEnabled(false);
  row->addWidget(apply_);
  row->addWidget(cancel_);
  form->addRow(row);
  progress_ = new QProgressBar;
  progress_->setRange(0, 1000);
  progress_->setValue(0);
  progress_->setTextVisible(false);
  form->addRow(progress_);
  connect(apply_, &QPushButton::clicked, this, &MainWindow::startSetup);
  connect(cancel_, &QPushButton::clicked, this, &MainWindow::cancelSetup);
  connect(method_, QOverload<int>::of(&QComboBox::currentIndexChanged), this, [this] {
    const bool cluster = method_->currentData().toInt() == int(ft::Method::Cluster);
    for (QWidget* w : {static_cast<QWidget*>(radius_), static_cast<QWidget*>(a_),
                       static_cast<QWidget*>(b_), static_cast<QWidget*>(p_)})
      w->setEnabled(cluster);
    eyelid_->setEnabled(!cluster);
  });
  return box;
}

QWidget* MainWindow::buildTimelinePanel() {
  auto* panel = new QWidget;
  auto* lay = new QVBoxLayout(panel);
  lay->setContentsMargins(4, 2, 4, 2);
  auto* bar = new QHBoxLayout;
  // Short labels: this row sets the window's minimum width.
  auto* add = new QPushButton(tr("Add pose"));
  add->setToolTip(tr("Put the pose selected in the pose list on the timeline at the cursor"));
  auto* del = new QPushButton(tr("Delete clip"));
  auto* reset = new QPushButton(tr("Reset"));
  play_ = new QPushButton(tr("Play"));
  loop_ = new QCheckBox(tr("Loop"));
  loop_->setChecked(true);
  fps_ = spin(1, 240, 1, 0, 30);
  timeLabel_ = new QLabel;
  timeLabel_->setMinimumWidth(110);
  // One menu entry per animation of the base (its glTF's own, imported Live
  // Link takes and OBJ sequences); the chosen one goes in at the cursor.
  auto* addAnimation = new QToolButton;
  addAnimation->setObjectName(QStringLiteral("addAnimation"));
  addAnimation->setText(tr("Add animation"));
  addAnimation->setToolTip(tr("Put a whole base animation on the timeline at the cursor, as one clip"));
  addAnimation->setPopupMode(QToolButton::InstantPopup);
  addAnimation->setToolButtonStyle(Qt::ToolButtonTextOnly);
  animationMenu_ = new QMenu(addAnimation);
  addAnimation->setMenu(animationMenu_);
  bar->addWidget(add);
  bar->addWidget(addAnimation);
  bar->addWidget(del);
  bar->addWidget(reset);
  bar->addSpacing(16);
  bar->addWidget(play_);
  bar->addWidget(loop_);
  bar->addWidget(new QLabel(tr("fps")));
  bar->addWidget(fps_);
  bar->addWidget(timeLabel_);
  bar->addStretch();
  lay->addLayout(bar);

  auto* body = new QHBoxLayout;
  timeline_ = new TimelineWidget(&project_);
  timeline_->setObjectName(QStringLiteral("timeline"));
  auto* scroll = new QScrollArea;
  scroll->setWidget(timeline_);
  scroll->setWidgetResizable(true);
  scroll->setMinimumHeight(130);
  body->addWidget(scroll, 1);

  // The selected clip, and on a second tab the keys of an animation clip.
  inspector_ = new QTabWidget;
  inspector_->setObjectName(QStringLiteral("clipInspector"));
  auto* insp = new QWidget;
  auto* form = new QFormLayout(insp);
  clipPose_ = new QLabel(tr("(none)"));
  clipStart_ = spin(0, 10000, 0.1, 3, 0);
  clipEnd_ = spin(0, 10000, 0.1, 3, 1);
  clipWeight_ = spin(-2, 2, 0.05, 3, 1);
  clipEaseIn_ = spin(-1, 1000, 0.05, 3, -1);
  clipEaseOut_ = spin(-1, 1000, 0.05, 3, -1);
  clipEaseIn_->setSpecialValueText(tr("auto"));
  clipEaseOut_->setSpecialValueText(tr("auto"));
  form->addRow(tr("Pose"), clipPose_);
  form->addRow(tr("Start (s)"), clipStart_);
  form->addRow(tr("End (s)"), clipEnd_);
  form->addRow(tr("Weight"), clipWeight_);
  form->addRow(tr("Ease in (s)"), clipEaseIn_);
  form->addRow(tr("Ease out (s)"), clipEaseOut_);
  inspector_->addTab(insp, tr("Clip"));

  // The keys of the selected animation clip, one pose column at a time.
  keysBox_ = new QWidget;
  auto* kf = new QFormLayout(keysBox_);
  keyPose_ = new QComboBox;
  keyPose_->setObjectName(QStringLiteral("keyPose"));
  keyIndex_ = new QSpinBox;
  keyIndex_->setObjectName(QStringLiteral("keyIndex"));
  keyIndex_->setRange(1, 1);
  keyIndex_->setKeyboardTracking(false);
  keyTime_ = new QLabel;
  keyWeight_ = spin(-ft::kMaxClipWeight, ft::kMaxClipWeight, 0.05, 3, 0);
  keyWeight_->setObjectName(QStringLiteral("keyWeight"));
  expand_ = new QPushButton(tr("Expand per pose"));
  expand_->setObjectName(QStringLiteral("expandClip"));
  expand_->setToolTip(tr("One clip per pose the animation drives, each with its own keys"));
  kf->addRow(tr("Pose"), keyPose_);
  auto* keyRow = new QHBoxLayout;
  keyRow->addWidget(keyIndex_);
  keyRow->addWidget(keyTime_, 1);
  kf->addRow(tr("Key"), keyRow);
  kf->addRow(tr("Weight"), keyWeight_);
  kf->addRow(expand_);
  inspector_->addTab(keysBox_, tr("Keys"));
  inspector_->setMaximumWidth(250);
  body->addWidget(inspector_);
  lay->addLayout(body, 1);

  connect(keyPose_, QOverload<int>::of(&QComboBox::currentIndexChanged), this, [this](int column) {
    if (!updatingInspector_ && column >= 0) selectClipKey(column, keyIndex_->value() - 1);
  });
  connect(keyIndex_, QOverload<int>::of(&QSpinBox::valueChanged), this, [this](int key) {
    if (!updatingInspector_) selectClipKey(keyPose_->currentIndex(), key - 1);
  });
  connect(keyWeight_, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this](double w) {
    if (!updatingInspector_) setClipKey(timeline_->selected(), keyPose_->currentIndex(), keyIndex_->value() - 1, w);
  });
  connect(expand_, &QPushButton::clicked, this, [this] { expandAnimationClip(timeline_->selected()); });

  connect(add, &QPushButton::clicked, this, [this] {
    if (pose_ < 0 || !project_.base()) {
      statusBar()->showMessage(tr("Select a pose in the pose list first"), 4000);
      return;
    }
    const double t = timeline_->time();
    addClip(QString::fromStdString(project_.base()->poses[size_t(pose_)].name), t, t + 1.0);
  });
  connect(del, &QPushButton::clicked, this, [this] {
    const int s = timeline_->selected();
    if (s < 0) return;
    ft::Timeline t = project_.timeline();
    t.clips.erase(t.clips.begin() + s);
    project_.undoStack()->push(new TimelineCommand(&project_, project_.timeline(), t, tr("Delete clip")));
  });
  connect(reset, &QPushButton::clicked, this, [this] {
    ft::Timeline t = project_.timeline();
    t.clips.clear();
    project_.undoStack()->push(new TimelineCommand(&project_, project_.timeline(), t, tr("Reset timeline")));
  });
  connect(play_, &QPushButton::clicked, this, [this] { setPlaying(!isPlaying()); });
  connect(fps_, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this](double f) {
    if (f == project_.timeline().fps) return;
    ft::Timeline t = project_.timeline();
    t.fps = f;
    project_.undoStack()->push(new TimelineCommand(&project_, project_.timeline(), t, tr("Frame rate")));
    if (isPlaying()) playTimer_.setInterval(int(1000 / f));
  });
  connect(timeline_, &TimelineWidget::timeChanged, this, [this](double t) {
    preview_ = Preview::Time;
    timeLabel_->setText(tr("t = %1 s  (frame %2)").arg(t, 0, 'f', 2).arg(int(std::lround(t * project_.timeline().fps))));
    updatePreview();
  });
  connect(timeline_, &TimelineWidget::selectionChanged, this, [this](int clip) {
    updateInspector();
    // An animation clip's keys are what one edits on it; a pose clip has none.
    const auto& clips = project_.timeline().clips;
    const bool animation = clip >= 0 && clip < int(clips.size()) && clips[size_t(clip)].isAnimation();
    inspector_->setCurrentIndex(animation ? 1 : 0);
  });

  auto edit = [this](QDoubleSpinBox* s, std::function<void(ft::Clip&, double)> f, QString text) {
    connect(s, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this, f, text](double v) {
      if (!updatingInspector_) editSelectedClip([&](ft::Clip& c) { f(c, v); }, text);
    });
  };
  edit(clipStart_, [](ft::Clip& c, double v) {
    if (!c.isAnimation()) {
      c.start = std::min(v, c.end - 0.01);
      return;
    }
    // As dragging the front edge: a trim, the keys stay where they are.
    const double s = std::clamp(v, std::max(0.0, c.start - c.offset), c.end - 0.01);
    c.offset += s - c.start;
    c.start = s;
  }, tr("Clip start"));
  edit(clipEnd_, [](ft::Clip& c, double v) {
    c.end = std::max(v, c.start + 0.01);
    if (c.isAnimation()) c.end = std::min(c.end, std::max(c.start + 0.01, c.timeOfKey(c.keys.duration())));
  }, tr("Clip end"));
  edit(clipWeight_, [](ft::Clip& c, double v) { c.weight = v; }, tr("Clip weight"));
  edit(clipEaseIn_, [](ft::Clip& c, double v) { c.easeIn = v; }, tr("Clip ease in"));
  edit(clipEaseOut_, [](ft::Clip& c, double v) { c.easeOut = v; }, tr("Clip ease out"));
  updateInspector();
  return panel;
}

void MainWindow::buildMenus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QAction* newProject = file->addAction(tr("&New project"), this, [this] {
    if (maybeSave()) project_.clear();
  }, QKeySequence::New);
  newProject->setObjectName(QStringLiteral("newProjectAction"));
  file->addAction(tr("&Open project…"), this, [this] {
    if (!maybeSave()) return;
    const QString f = QFileDialog::getOpenFileName(this, tr("Open project"), QString(), tr(kProjectFilter));
    if (!f.isEmpty()) openProject(f);
  }, QKeySequence::Open);
  recentMenu_ = file->addMenu(tr("Open &recent"));
  recentMenu_->setObjectName(QStringLiteral("recentMenu"));
  rebuildRecentMenu();
  file->addAction(tr("&Save project"), this, [this] {
    const QString f = saveDestination();
    if (!f.isEmpty()) saveProject(f);
  }, QKeySequence::Save);
  file->addAction(tr("Save project &as…"), this, [this] {
    const QString f = QFileDialog::getSaveFileName(this, tr("Save project as"), project_.projectFile(), tr(kProjectFilter));
    if (!f.isEmpty()) saveProject(f);
  }, QKeySequence::SaveAs);
  file->addSeparator();
  file->addAction(tr("Open &base…"), this, [this] {
    const QString m = QFileDialog::getOpenFileName(this, tr("Open base mesh or glTF with morph targets"),
                                                   QString(), tr(kMeshFilter));
    if (m.isEmpty()) return;
    QString shapes;
    const QString ext = QFileInfo(m).suffix().toLower();
    if (ext != QLatin1String("gltf") && ext != QLatin1String("glb")) {
      const QString guess = QFileInfo(m).dir().filePath(QStringLiteral("shapes"));
      shapes = QFileDialog::getExistingDirectory(this, tr("Folder of blendshape OBJs"),
                                                 QFileInfo::exists(guess) ? guess : QFileInfo(m).path());
      if (shapes.isEmpty()) return;
    }
    openBase(m, shapes);
  });
  file->addAction(tr("Open &target…"), this, [this] {
    const QString m = QFileDialog::getOpenFileName(this, tr("Open target mesh"), QString(), tr(kMeshFilter));
    if (!m.isEmpty()) openTarget(m);
  });
  file->addAction(tr("Import base landmarks…"), this, [this] {
    const QString f = QFileDialog::getOpenFileName(this, tr("Base landmarks"), QString(), tr("Landmarks (*.json)"));
    if (!f.isEmpty()) importLandmarks(Model::Base, f);
  });
  file->addAction(tr("Import target landmarks…"), this, [this] {
    const QString f = QFileDialog::getOpenFileName(this, tr("Target landmarks"), QString(), tr("Landmarks (*.json)"));
    if (!f.isEmpty()) importLandmarks(Model::Target, f);
  });
  file->addAction(tr("Import &Live Link take…"), this, [this] {
    const QString f = QFileDialog::getOpenFileName(this, tr("Live Link Face take"), QString(),
                                                   tr("Live Link Face CSV (*.csv);;All files (*)"));
    if (!f.isEmpty()) importLiveLink(f);
  });
  file->addAction(tr("Import base OBJ se&quence…"), this, [this] {
    const QString d = QFileDialog::getExistingDirectory(this, tr("Folder of OBJ frames of the base (<name>_<frame>.obj)"),
                                                        project_.basePath().isEmpty() ? QString()
                                                                                      : QFileInfo(project_.basePath()).path());
    if (!d.isEmpty()) importObjSequence(d);
  });
  file->addAction(tr("Load ground &truth…"), this, [this] {
    const QString d = QFileDialog::getExistingDirectory(
        this, tr("Ground truth folder: truth/<pose>.obj, optional face_mask.txt"),
        project_.targetPath().isEmpty() ? QString() : QFileInfo(project_.targetPath()).path());
    if (!d.isEmpty()) loadGroundTruth(d);
  });
  file->addSeparator();
  file->addAction(tr("&Export…"), this, [this] {
    ExportDialog d(&project_, this);
    d.exec();
  }, QKeySequence(tr("Ctrl+E")));
  file->addSeparator();
  file->addAction(tr("&Quit"), this, &QWidget::close, QKeySequence::Quit);

  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  QAction* undo = project_.undoStack()->createUndoAction(this, tr("&Undo"));
  undo->setShortcut(QKeySequence::Undo);
  QAction* redo = project_.undoStack()->createRedoAction(this, tr("&Redo"));
  redo->setShortcut(QKeySequence::Redo);
  edit->addAction(undo);
  edit->addAction(redo);

  // View toolbar and menu share the actions.
  QMenu* viewMenu = menuBar()->addMenu(tr("&View"));
  QToolBar* tb = addToolBar(tr("View"));
  tb->setObjectName(QStringLiteral("viewToolbar"));
  linkAction_ = new QAction(tr("Link cameras"), this);
  linkAction_->setCheckable(true);
  linkAction_->setChecked(true);
  connect(linkAction_, &QAction::toggled, this, &MainWindow::setCamerasLinked);
  auto preset = [this](const QString& name, MeshView::Preset p, const QString& key) {
    auto* a = new QAction(name, this);
    a->setShortcut(QKeySequence(key));
    connect(a, &QAction::triggered, this, [this, p] {
      views_[0]->setPreset(p);
      if (!linkAction_->isChecked()) views_[1]->setPreset(p);
      renderBoth();
    });
    return a;
  };
  QAction* front = preset(tr("Front"), MeshView::Preset::Front, QStringLiteral("1"));
  QAction* side = preset(tr("Side"), MeshView::Preset::Side, QStringLiteral("3"));
  QAction* top = preset(tr("Top"), MeshView::Preset::Top, QStringLiteral("7"));
  auto* frame = new QAction(tr("Frame all"), this);
  frame->setShortcut(QKeySequence(QStringLiteral("F")));
  connect(frame, &QAction::triggered, this, [this] {
    views_[0]->frameAll();
    views_[1]->frameAll();
    renderBoth();
  });
  auto* displayGroup = new QActionGroup(this);
  const std::pair<QString, MeshView::Display> modes[] = {{tr("Shaded"), MeshView::Display::Shaded},
                                                         {tr("Wireframe"), MeshView::Display::Wireframe},
                                                         {tr("Shaded + edges"), MeshView::Display::ShadedEdges}};
  QList<QAction*> displayActions;
  for (const auto& [name, mode] : modes) {
    auto* a = displayGroup->addAction(name);
    a->setCheckable(true);
    a->setChecked(mode == MeshView::Display::Shaded);
    const MeshView::Display m = mode;
    connect(a, &QAction::triggered, this, [this, m] {
      views_[0]->setDisplay(m);
      views_[1]->setDisplay(m);
      renderBoth();
    });
    displayActions << a;
  }
  regionsAction_ = new QAction(tr("Regions"), this);
  regionsAction_->setCheckable(true);
  regionsAction_->setToolTip(tr("Colour the 14 geodesic regions (METHOD.md §4.1) on both models"));
  connect(regionsAction_, &QAction::toggled, this, &MainWindow::setShowRegions);
  heatmapAction_ = new QAction(tr("Error heatmap"), this);
  heatmapAction_->setCheckable(true);
  heatmapAction_->setEnabled(false);
  heatmapAction_->setToolTip(tr("Colour the target by its distance to the ground truth at the previewed pose "
                                "(File > Load ground truth; needs a setup and a pose with a truth)"));
  connect(heatmapAction_, &QAction::toggled, this, &MainWindow::setShowErrorHeatmap);
  pickAction_ = new QAction(tr("Pick landmarks"), this);
  pickAction_->setCheckable(true);
  pickAction_->setChecked(true);
  pickAction_->setToolTip(tr("A click on the model places the current landmark; a placed one can be dragged"));
  connect(pickAction_, &QAction::toggled, this, [this](bool on) {
    views_[0]->setLandmarkDragEnabled(on);
    views_[1]->setLandmarkDragEnabled(on);
  });
  views_[0]->setLandmarkDragEnabled(true);
  views_[1]->setLandmarkDragEnabled(true);
  auto* playAction = new QAction(tr("Play/Pause"), this);
  playAction->setShortcut(QKeySequence(Qt::Key_Space));
  connect(playAction, &QAction::triggered, this, [this] { setPlaying(!isPlaying()); });
  addAction(playAction);

  for (QAction* a : {linkAction_, front, side, top, frame}) tb->addAction(a), viewMenu->addAction(a);
  tb->addSeparator();
  viewMenu->addSeparator();
  for (QAction* a : displayActions) tb->addAction(a), viewMenu->addAction(a);
  tb->addSeparator();
  viewMenu->addSeparator();
  for (QAction* a : {regionsAction_, heatmapAction_, pickAction_}) tb->addAction(a), viewMenu->addAction(a);
  viewMenu->addAction(playAction);

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  QAction* demo = help->addAction(tr("Open &demo project"), this, [this] {
    if (maybeSave()) openDemoProject();
  });
  demo->setEnabled(!demoProject().isEmpty());
  help->addSeparator();
  help->addAction(tr("&About FaceTransfer"), this, [this] {
    QMessageBox::about(this, tr("About FaceTransfer"), aboutText());
  });
}

QString MainWindow::aboutText() const {
  const QString version = QCoreApplication::applicationVersion();
  return tr("<h3>FaceTransfer %1</h3>"
            "<p>Carries facial expressions and animations from a base face model to any target face mesh, "
            "whatever its topology.</p>"
            "<p>Built with Qt %2 and VTK %3.</p>")
      .arg(version.isEmpty() ? tr("(version unknown)") : version.toHtmlEscaped(),
           QString::fromLatin1(qVersion()), QString::fromLatin1(vtkVersion::GetVTKVersion()));
}

// === Messages, title, recent files

void MainWindow::showError(const QString& title, const QString& text) {
  if (prompts_) QMessageBox::critical(this, title, text);
  else std::cerr << title.toStdString() << ": " << text.toStdString() << "\n";
  statusBar()->showMessage(text, 8000);
}

void MainWindow::updateTitle() {
  const QString name = project_.projectFile().isEmpty() ? tr("Untitled")
                                                        : QFileInfo(project_.projectFile()).fileName();
  setWindowTitle(QStringLiteral("%1%2 — FaceTransfer").arg(name, project_.isModified() ? "*" : ""));
}

bool MainWindow::maybeSave() {
  if (!project_.isModified() || !prompts_) return true;
  const auto r = QMessageBox::warning(this, tr("Unsaved changes"),
                                      tr("The project has unsaved changes. Save them?"),
                                      QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
  if (r == QMessageBox::Cancel) return false;
  if (r == QMessageBox::Discard) return true;
  const QString f = saveDestination();
  return !f.isEmpty() && saveProject(f);
}

QString MainWindow::saveDestination() {
  const QString f = project_.projectFile();
  // A shipped project (the installed demo) is never written over: as a user
  // it would fail, as root it would change a file the package owns.
  if (!f.isEmpty() && !isShippedFile(f)) return f;
  return QFileDialog::getSaveFileName(this, tr("Save project"), QString(), tr(kProjectFilter));
}

void MainWindow::addRecent(const QString& file) {
  QSettings s;
  QStringList r = s.value(QStringLiteral("recent")).toStringList();
  r.removeAll(file);
  r.prepend(file);
  while (r.size() > kMaxRecent) r.removeLast();
  s.setValue(QStringLiteral("recent"), r);
  rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu() {
  recentMenu_->clear();
  const QStringList r = QSettings().value(QStringLiteral("recent")).toStringList();
  for (const QString& f : r)
    recentMenu_->addAction(QFileInfo(f).fileName() + QStringLiteral("   ") + QFileInfo(f).path(), this, [this, f] {
      if (maybeSave()) openProject(f);
    });
  recentMenu_->setEnabled(!r.isEmpty());
}

void MainWindow::closeEvent(QCloseEvent* e) {
  if (!maybeSave()) {
    e->ignore();
    return;
  }
  setPlaying(false);
  // A clean exit leaves no autosave to recover.
  QFile::remove(autosavePath());
  e->accept();
}

// === Files

bool MainWindow::runOnWorker(const QString& what, const std::function<void()>& work, QString* error) {
  if (workerBusy_) {
    *error = tr("%1: the app is still reading another file").arg(what);
    return false;
  }
  workerBusy_ = true;
  QApplication::setOverrideCursor(Qt::WaitCursor);
  QFuture<QString> job = QtConcurrent::run([work, gate = workerGate_]() -> QString {
    try {
      if (gate) gate();
      work();
    } catch (const std::exception& e) {
      return QString::fromStdString(e.what());
    }
    return QString();
  });
  // The window keeps painting meanwhile; a busy dialog (window-modal, so
  // no edit can interleave) comes up if the reading takes a while.
  QProgressDialog busy(what, QString(), 0, 0, this);
  busy.setObjectName(QStringLiteral("busyDialog"));
  busy.setWindowModality(Qt::WindowModal);
  busy.setMinimumDuration(400);
  busy.setCancelButton(nullptr);
  QFutureWatcher<QString> watcher;
  QEventLoop loop;
  connect(&watcher, &QFutureWatcher<QString>::finished, &loop, &QEventLoop::quit);
  watcher.setFuture(job);
  if (!job.isFinished()) loop.exec(QEventLoop::ExcludeUserInputEvents);
  busy.close();
  QApplication::restoreOverrideCursor();
  workerBusy_ = false;
  *error = job.result();
  return error->isEmpty();
}

bool MainWindow::openBase(const QString& mesh, const QString& shapesDir) {
  Project::BaseRead read;
  QString error;
  if (!runOnWorker(tr("Reading the base %1…").arg(QFileInfo(mesh).fileName()),
                   [&] { read = Project::readBase(mesh, shapesDir); }, &error)) {
    showError(tr("Cannot open the base"), error);
    return false;
  }
  project_.adoptBase(std::move(read));
  statusBar()->showMessage(tr("Base: %1 vertices, %2 poses")
                               .arg(project_.base()->neutral.vertexCount())
                               .arg(project_.base()->poses.size()), 5000);
  return true;
}

bool MainWindow::openTarget(const QString& mesh) {
  std::shared_ptr<const ft::Mesh> read;
  QString error;
  if (!runOnWorker(tr("Reading the target %1…").arg(QFileInfo(mesh).fileName()),
                   [&] { read = Project::readTarget(mesh); }, &error)) {
    showError(tr("Cannot open the target"), error);
    return false;
  }
  project_.adoptTarget(std::move(read), mesh);
  return true;
}

bool MainWindow::importLandmarks(Model m, const QString& file) {
  const ft::Mesh* mesh = project_.mesh(m);
  if (!mesh) {
    showError(tr("Cannot import landmarks"), tr("Open the %1 mesh first").arg(m == Model::Base ? tr("base") : tr("target")));
    return false;
  }
  try {
    const PointArray pts = toPoints(ft::readLandmarks(file.toStdString(), *mesh));
    // One undoable step per point keeps the history uniform.
    project_.undoStack()->beginMacro(tr("Import landmarks"));
    for (int p = 0; p < kPointCount; ++p)
      project_.undoStack()->push(new SetPointCommand(&project_, m, p, pts[p]));
    project_.undoStack()->endMacro();
  } catch (const std::exception& e) {
    showError(tr("Cannot import landmarks"), QString::fromStdString(e.what()));
    return false;
  }
  return true;
}

bool MainWindow::importLiveLink(const QString& csv) {
  QStringList notes;
  try {
    notes = project_.importLiveLink(csv);
  } catch (const std::exception& e) {
    showError(tr("Cannot import the Live Link take"), QString::fromStdString(e.what()));
    return false;
  }
  statusBar()->showMessage(tr("%1: %2").arg(QFileInfo(csv).fileName(), notes.join(QStringLiteral("; "))), 8000);
  return true;
}

bool MainWindow::importObjSequence(const QString& dir) {
  // Read, and with a setup transferred, on a worker.
  Project::ObjSequenceRead read;
  QString error;
  const auto base = project_.baseShared();
  const auto setup = project_.setupShared();
  const auto transferred = project_.transferredShared();
  QStringList notes;
  if (!runOnWorker(tr("Reading the OBJ sequence %1…").arg(QFileInfo(dir).fileName()),
                   [&] { read = Project::readObjSequence(dir, 0, base, setup, transferred); }, &error)) {
    showError(tr("Cannot import the OBJ sequence"), error);
    return false;
  }
  try {
    notes = project_.adoptObjSequence(std::move(read));
  } catch (const std::exception& e) {
    showError(tr("Cannot import the OBJ sequence"), QString::fromStdString(e.what()));
    return false;
  }
  statusBar()->showMessage(tr("%1: %2").arg(QFileInfo(dir).fileName(), notes.join(QStringLiteral("; "))), 8000);
  return true;
}

bool MainWindow::loadGroundTruth(const QString& dir) {
  const auto target = project_.targetShared();
  if (!target) {
    showError(tr("Cannot load the ground truth"), tr("%1: open the target before its ground truth").arg(dir));
    return false;
  }
  std::shared_ptr<const Project::GroundTruth> read;
  QString error;
  if (!runOnWorker(tr("Reading the ground truth in %1…").arg(dir), [&] { read = Project::readGroundTruth(dir, *target); },
                   &error)) {
    showError(tr("Cannot load the ground truth"), error);
    return false;
  }
  if (project_.targetShared() != target) {
    showError(tr("Cannot load the ground truth"), tr("%1: the target changed while it was read").arg(dir));
    return false;
  }
  project_.adoptGroundTruth(std::move(read), dir);
  const ft::EvalCase* gt = project_.groundTruth();
  int matched = 0;
  for (const auto& name : project_.poseNames()) matched += project_.truthOf(name) != nullptr;
  statusBar()->showMessage(tr("Ground truth: %1 shapes, %2 of them poses of the base; %3 of %4 vertices scored")
                               .arg(gt->expressions.size())
                               .arg(matched)
                               .arg(std::count(gt->mask.begin(), gt->mask.end(), 1))
                               .arg(gt->mask.size()),
                           6000);
  return true;
}

bool MainWindow::openProject(const QString& file) {
  // The meshes are read on a worker; the document changes in one step after.
  const QString abs = QFileInfo(file).absoluteFilePath();
  std::shared_ptr<const Project::Contents> read;
  QString error;
  if (!runOnWorker(tr("Opening %1…").arg(QFileInfo(abs).fileName()), [&] { read = Project::readProjectFile(abs); },
                   &error)) {
    showError(tr("Cannot open the project"), error);
    return false;
  }
  project_.adopt(*read, abs);
  project_.setModified(false);
  addRecent(project_.projectFile());
  updateTitle();
  return true;
}

bool MainWindow::openDemoProject() {
  const QString f = demoProject();
  if (f.isEmpty()) {
    showError(tr("Cannot open the demo project"), tr("No demo project was installed with this copy of FaceTransfer"));
    return false;
  }
  return openProject(f);
}

bool MainWindow::saveProject(const QString& file) {
  // Saving the demo under a new name must not orphan its autosave in the
  // user's data folder.
  const QString previousAutosave = autosavePath();
  try {
    project_.save(file);
  } catch (const std::exception& e) {
    showError(tr("Cannot save the project"), QString::fromStdString(e.what()));
    return false;
  }
  QFile::remove(previousAutosave);
  QFile::remove(QFileInfo(file).absoluteFilePath() + QStringLiteral(".autosave"));
  addRecent(project_.projectFile());
  updateTitle();
  statusBar()->showMessage(tr("Saved %1").arg(project_.projectFile()), 4000);
  return true;
}

// === Model changes

void MainWindow::rebuildPoseList() {
  const ft::BaseModel* b = project_.base();
  baseDisplacements_.clear();
  const QSignalBlocker block(poses_);
  poses_->clear();
  if (b) {
    for (size_t k = 0; k < b->poses.size(); ++k) {
      baseDisplacements_.push_back(b->poses[k].displacement);
      // Frames of imported OBJ sequences are an animation's keys, not poses to pick.
      if (int(k) < project_.keyPoseStart()) poses_->addItem(QString::fromStdString(b->poses[k].name));
    }
  }
  poses_->setCurrentRow(pose_ < poses_->count() ? pose_ : -1);
}

void MainWindow::rebuildAnimationList() {
  animationMenu_->clear();
  const auto& anims = project_.animations();
  for (size_t i = 0; i < anims.size(); ++i) {
    const auto& a = anims[i];
    animationMenu_->addAction(tr("%1   (%2 keys of %3 poses, %4 s)")
                                  .arg(a.name)
                                  .arg(a.keys.times.size())
                                  .arg(a.keys.poses.size())
                                  .arg(a.keys.duration(), 0, 'f', 2),
                              this, [this, i] { addAnimationClip(int(i), timeline_->time()); });
  }
  if (anims.empty()) {
    QAction* none = animationMenu_->addAction(tr("(none: open a glTF base with an animation, or use File > Import)"));
    none->setEnabled(false);
  }
}

void MainWindow::onBaseChanged() {
  const ft::BaseModel* b = project_.base();
  pose_ = -1;
  preview_ = Preview::Neutral;
  rebuildPoseList();
  views_[0]->setMesh(b ? &b->neutral : nullptr);
  views_[0]->setTitle(b ? tr("Base: %1  (%2 vertices, %3 poses)")
                              .arg(QFileInfo(project_.basePath()).fileName())
                              .arg(b->neutral.vertexCount())
                              .arg(b->poses.size())
                        : tr("Base"));
  refreshGlyphs(Model::Base);
  syncCamera(1);
  renderBoth();
}

void MainWindow::onTargetChanged() {
  const ft::Mesh* t = project_.target();
  views_[1]->setMesh(t);
  views_[1]->setTitle(t ? tr("Target: %1  (%2 vertices)")
                              .arg(QFileInfo(project_.targetPath()).fileName())
                              .arg(t->vertexCount())
                        : tr("Target"));
  refreshGlyphs(Model::Target);
  syncCamera(0);
  renderBoth();
}

void MainWindow::onSetupChanged() {
  heatmapScale_ = -1;
  // The old match (or none) must not stay on screen.
  onTargetHovered(views_[1]->hoveredVertex());
  refreshRegions();
  updatePreview();
}

void MainWindow::refreshGlyphs(Model m) {
  views_[int(m)]->setPoints(project_.points(m), landmarks_ && landmarks_->model() == m ? landmarks_->current() : -1);
}

int MainWindow::matchedBaseVertex(int targetVertex) const {
  const ft::TransferSetup* s = project_.setup();
  if (!s || targetVertex < 0 || size_t(targetVertex) >= s->correspondence().size()) return -1;
  // METHOD.md §4.2: a target vertex matches a point on a base triangle.
  const auto& tri = s->correspondence().vertex[size_t(targetVertex)];
  const auto& w = s->correspondence().weight[size_t(targetVertex)];
  const int k = int(std::max_element(w.begin(), w.end()) - w.begin());
  return tri[size_t(k)];
}

void MainWindow::onTargetHovered(int v) {
  hoverTarget_ = v;
  const int b = matchedBaseVertex(v);
  const bool baseChanged = views_[0]->highlight() != b, targetChanged = views_[1]->highlight() != v;
  views_[0]->setHighlight(b);
  views_[1]->setHighlight(v);
  const ft::TransferSetup* s = project_.setup();
  if (v < 0) {
    hoverStatus_->clear();
  } else if (!s) {
    hoverStatus_->setText(tr("Target vertex %1 (Apply the setup to see its base match)").arg(v));
  } else if (b < 0) {
    hoverStatus_->setText(tr("Target vertex %1 (the cluster method matches no vertices)").arg(v));
  } else {
    const auto& w = s->correspondence().weight[size_t(v)];
    const int label = size_t(v) < s->targetRegions().label.size() ? s->targetRegions().label[size_t(v)] : -1;
    const QString region = label >= 0 && label < ft::kLandmarkCount
                               ? tr(", region %1").arg(QString::fromLatin1(ft::kLandmarkNames[label]))
                               : QString();
    const QString text = tr("Target vertex %1 → base vertex %2 (weight %3%4)")
                             .arg(v)
                             .arg(b)
                             .arg(*std::max_element(w.begin(), w.end()), 0, 'f', 2)
                             .arg(region);
    hoverStatus_->setText(hoverStatus_->fontMetrics().elidedText(text, Qt::ElideRight, hoverStatus_->maximumWidth()));
  }
  // Only the views whose marker moved are drawn again.
  if (baseChanged) views_[0]->requestRender();
  if (targetChanged) views_[1]->requestRender();
}

void MainWindow::refreshRegions() {
  const ft::TransferSetup* s = project_.setup();
  const bool on = regionsAction_ && regionsAction_->isChecked() && s;
  views_[0]->setRegions(on ? s->baseRegions().label : std::vector<int>{});
  views_[1]->setRegions(on ? s->targetRegions().label : std::vector<int>{});
  renderBoth();
}

void MainWindow::setShowRegions(bool on) {
  if (regionsAction_->isChecked() != on) regionsAction_->setChecked(on);
  if (on && !project_.setup())
    statusBar()->showMessage(tr("Regions appear once the setup is computed (Apply)"), 5000);
  refreshRegions();
}

void MainWindow::setCamerasLinked(bool on) {
  if (linkAction_->isChecked() != on) linkAction_->setChecked(on);
  if (on) syncCamera(0);
  renderBoth();
}

void MainWindow::syncCamera(int from) {
  if (syncing_ || !linkAction_ || !linkAction_->isChecked()) return;
  const int to = 1 - from;
  if (!views_[from]->hasMesh() || !views_[to]->hasMesh()) return;
  syncing_ = true;
  views_[to]->followCamera(*views_[from]);
  views_[to]->requestRender();
  syncing_ = false;
}

void MainWindow::renderBoth() {
  // Deferred: the several changes of one user action (a new setup recolours
  // and re-poses both views) cost one render per view, not one each, and
  // the two renders fall in different passes of the event loop.
  views_[0]->requestRender();
  views_[1]->requestRender();
}

QImage MainWindow::renderViews() {
  const QImage a = views_[0]->renderImage(), b = views_[1]->renderImage();
  QImage out(a.width() + b.width(), std::max(a.height(), b.height()), QImage::Format_RGB888);
  out.fill(Qt::black);
  for (int y = 0; y < a.height(); ++y) memcpy(out.scanLine(y), a.constScanLine(y), size_t(a.width()) * 3);
  for (int y = 0; y < b.height(); ++y)
    memcpy(out.scanLine(y) + size_t(a.width()) * 3, b.constScanLine(y), size_t(b.width()) * 3);
  return out;
}

// === Preview

void MainWindow::selectPose(int index) { poses_->setCurrentRow(index); }

void MainWindow::setPoseWeight(double w) { poseWeight_->setValue(int(std::lround(w * 100))); }

void MainWindow::setTime(double t) {
  timeline_->setTime(t);
  preview_ = Preview::Time;
  updatePreview();
}

void MainWindow::updatePreview() {
  const ft::BaseModel* b = project_.base();
  const ft::Mesh* t = project_.target();
  const auto& tp = project_.transferredPoses();
  const bool haveTransfer = t && b && tp.size() == b->poses.size();
  if (preview_ == Preview::Pose && b && pose_ >= 0 && pose_ < int(b->poses.size())) {
    // base: neutral + w*D; target: neutral + w*transferred (METHOD.md §2, §4.3)
    views_[0]->setPositions(positionsPlus(b->neutral.positions, baseDisplacements_[size_t(pose_)], poseWeightValue_));
    if (t) views_[1]->setPositions(haveTransfer ? positionsPlus(t->positions, tp[size_t(pose_)], poseWeightValue_) : t->positions);
  } else if (preview_ == Preview::Time && b) {
    const auto w = project_.timeline().weightsAt(timeline_->time(), project_.poseNames());
    ft::Points out;
    ft::evaluateFrame(b->neutral.positions, baseDisplacements_, w, out);
    views_[0]->setPositions(out);
    if (t) {
      // The setup's frame sums the base poses first when many are active
      // (issue 5: a 100k frame with all 53 in <= 5 ms); the same frame.
      if (haveTransfer && project_.setup()) project_.setup()->evaluateFrame(t->positions, *b, tp, w, out);
      else if (haveTransfer) ft::evaluateFrame(t->positions, tp, w, out);
      views_[1]->setPositions(haveTransfer ? out : t->positions);
    }
  } else {
    if (b) views_[0]->setPositions(b->neutral.positions);
    if (t) views_[1]->setPositions(t->positions);
  }
  refreshHeatmap();
  renderBoth();
}

void MainWindow::setShowErrorHeatmap(bool on) {
  if (heatmapAction_->isChecked() != on) heatmapAction_->setChecked(on);
  refreshHeatmap();
  views_[1]->requestRender();
}

double MainWindow::errorHeatmapScale() {
  if (heatmapScale_ >= 0) return heatmapScale_;
  const ft::EvalCase* gt = project_.groundTruth();
  const ft::BaseModel* b = project_.base();
  const ft::Mesh* t = project_.target();
  const auto& tp = project_.transferredPoses();
  if (!gt || !b || !t || tp.size() != b->poses.size()) return 0;
  std::vector<double> errors, motion;
  for (size_t k = 0; k < b->poses.size(); ++k) {
    const ft::Points* truth = project_.truthOf(b->poses[k].name);
    if (!truth) continue;
    const ft::Points pred = positionsPlus(t->positions, tp[k], 1.0);
    const std::vector<double> e = ft::vertexErrors(*gt, *truth, pred);
    for (size_t i = 0; i < e.size(); ++i)
      if (gt->mask[i]) {
        errors.push_back(e[i]);
        motion.push_back(((*truth)[i] - t->positions[i]).norm());
      }
  }
  if (errors.empty()) return 0;
  heatmapScale_ = ftrender::defaultErrorScale(errors, motion);
  return heatmapScale_;
}

void MainWindow::refreshHeatmap() {
  if (!heatmapAction_) return;
  const ft::BaseModel* b = project_.base();
  const ft::Mesh* t = project_.target();
  const ft::EvalCase* gt = project_.groundTruth();
  const auto& tp = project_.transferredPoses();
  const bool posePreview = preview_ == Preview::Pose && b && t && pose_ >= 0 && pose_ < int(b->poses.size()) &&
                           tp.size() == b->poses.size();
  const ft::Points* truth = posePreview && gt ? project_.truthOf(b->poses[size_t(pose_)].name) : nullptr;
  heatmapAction_->setEnabled(truth != nullptr);
  if (!truth || !heatmapAction_->isChecked()) {
    views_[1]->clearErrorHeatmap();
    heatmapStatus_->clear();
    return;
  }
  // Truth at the previewed weight, as the prediction is: neutral + w (truth - neutral).
  const double w = poseWeightValue_;
  ft::Points scaledTruth(t->positions.size());
  for (size_t i = 0; i < scaledTruth.size(); ++i) scaledTruth[i] = t->positions[i] + w * ((*truth)[i] - t->positions[i]);
  const ft::Points pred = positionsPlus(t->positions, tp[size_t(pose_)], w);
  const std::string& name = b->poses[size_t(pose_)].name;
  const ft::EvalRow row = ft::scoreExpression(*gt, name, scaledTruth, pred);
  const double top = errorHeatmapScale();
  const std::string units = gt->units.empty() ? std::string("mesh units") : gt->units;
  views_[1]->setErrorHeatmap(ft::vertexErrors(*gt, scaledTruth, pred), gt->mask, top,
                             QString::fromStdString(ftrender::errorBarTitle(gt->units)));
  const QString erel = std::isfinite(row.eRel) ? QString::number(row.eRel, 'f', 3) : tr("n/a");
  heatmapStatus_->setText(tr("%1 vs ground truth: E_rel %2 at weight %3, max error %4 %5")
                              .arg(QString::fromStdString(name), erel)
                              .arg(w, 0, 'f', 2)
                              .arg(row.maxAbs, 0, 'g', 3)
                              .arg(QString::fromStdString(units)));
}

// === Setup on a worker

void MainWindow::readSettingsWidgets() {
  ft::Settings s = project_.settings();
  s.method = ft::Method(method_->currentData().toInt());
  s.cluster.radius = radius_->value();
  s.cluster.a = a_->value();
  s.cluster.b = b_->value();
  s.cluster.p = p_->value();
  s.smoothDepth = smooth_->value();
  s.eyelidCorrection = eyelid_->isChecked();
  s.geodesic = ft::GeodesicAlgorithm(geodesic_->currentData().toInt());
  project_.setSettings(s);
}

void MainWindow::writeSettingsWidgets() {
  const ft::Settings& s = project_.settings();
  method_->setCurrentIndex(method_->findData(int(s.method)));
  radius_->setValue(s.cluster.radius);
  a_->setValue(s.cluster.a);
  b_->setValue(s.cluster.b);
  p_->setValue(s.cluster.p);
  smooth_->setValue(s.smoothDepth);
  eyelid_->setChecked(s.eyelidCorrection);
  geodesic_->setCurrentIndex(geodesic_->findData(int(s.geodesic)));
  const bool cluster = s.method == ft::Method::Cluster;
  for (QWidget* w : {static_cast<QWidget*>(radius_), static_cast<QWidget*>(a_),
                     static_cast<QWidget*>(b_), static_cast<QWidget*>(p_)})
    w->setEnabled(cluster);
  eyelid_->setEnabled(!cluster);
}

bool MainWindow::setupRunning() const { return watcher_.isRunning(); }

void MainWindow::startSetup() {
  if (setupRunning()) return;
  if (!project_.base() || !project_.target()) {
    showError(tr("Cannot compute the setup"), tr("Open a base and a target first"));
    emit setupFinished(false);
    return;
  }
  for (Model m : {Model::Base, Model::Target})
    if (!project_.landmarksComplete(m)) {
      showError(tr("Cannot compute the setup"),
                tr("Place all 16 points on the %1 first").arg(m == Model::Base ? tr("base") : tr("target")));
      emit setupFinished(false);
      return;
    }
  readSettingsWidgets();
  setupBase_ = project_.baseShared();
  setupTarget_ = project_.targetShared();
  const auto base = setupBase_;
  const auto target = setupTarget_;
  const ft::Landmarks bl = project_.landmarks(Model::Base), tl = project_.landmarks(Model::Target);
  const ft::Settings settings = project_.settings();
  cancelFlag_ = std::make_shared<std::atomic<bool>>(false);
  progressValue_ = std::make_shared<std::atomic<int>>(0);
  const auto cancel = cancelFlag_;
  const auto progress = progressValue_;
  apply_->setEnabled(false);
  cancel_->setEnabled(true);
  progress_->setValue(0);
  progressPoll_.start();
  statusBar()->showMessage(tr("Computing the transfer setup…"));
  watcher_.setFuture(QtConcurrent::run([=]() -> SetupResult {
    SetupResult r;
    // Setup 0..80 %, the poses 80..100 %; a false return cancels (ft::Cancelled).
    auto scaled = [cancel, progress](double lo, double hi) -> ft::ProgressFn {
      return [=](const std::string&, double f) {
        progress->store(int(1000 * (lo + (hi - lo) * std::clamp(f, 0.0, 1.0))));
        return !cancel->load();
      };
    };
    try {
      auto setup = std::make_shared<ft::TransferSetup>(*base, bl, *target, tl, settings, scaled(0, 0.8));
      r.poses = ft::transferPoses(*setup, *base, scaled(0.8, 1.0));
      r.setup = std::move(setup);
    } catch (const ft::Cancelled&) {
      r.cancelled = true;
    } catch (const std::exception& e) {
      r.error = QString::fromStdString(e.what());
    }
    return r;
  }));
}

void MainWindow::cancelSetup() {
  if (cancelFlag_) cancelFlag_->store(true);
}

void MainWindow::onSetupFinished() {
  progressPoll_.stop();
  apply_->setEnabled(true);
  cancel_->setEnabled(false);
  SetupResult r = watcher_.result();
  if (r.cancelled) {
    progress_->setValue(0);
    statusBar()->showMessage(tr("Setup cancelled"), 4000);
    emit setupFinished(false);
    return;
  }
  if (!r.error.isEmpty()) {
    progress_->setValue(0);
    showError(tr("The setup failed"), r.error);
    emit setupFinished(false);
    return;
  }
  if (setupBase_ != project_.baseShared() || setupTarget_ != project_.targetShared()) {
    statusBar()->showMessage(tr("The models changed while computing: apply again"), 5000);
    emit setupFinished(false);
    return;
  }
  progress_->setValue(1000);
  QString warn = r.setup->warnings().empty() ? QString()
                 : QStringLiteral("  (") + QString::fromStdString(r.setup->warnings().front()) + ")";
  const auto lids = r.setup->lidScales();
  if (lids[0] != 1 || lids[1] != 1)
    warn += tr("; lids' motion scaled by %1 (right) and %2 (left) so that a blink closes the target's eyes")
                .arg(lids[0], 0, 'f', 2)
                .arg(lids[1], 0, 'f', 2);
  project_.setSetup(std::move(r.setup), std::move(r.poses));
  statusBar()->showMessage(tr("Setup ready: %1 poses transferred%2").arg(project_.transferredPoses().size()).arg(warn), 6000);
  emit setupFinished(true);
}

bool MainWindow::computeSetupBlocking() {
  QEventLoop loop;
  bool ok = false;
  auto c = connect(this, &MainWindow::setupFinished, &loop, [&](bool r) {
    ok = r;
    loop.quit();
  });
  startSetup();
  if (setupRunning()) loop.exec();
  disconnect(c);
  return ok && project_.setup();
}

// === Timeline

void MainWindow::addClip(const QString& pose, double start, double end) {
  ft::Timeline t = project_.timeline();
  ft::Clip c;
  c.pose = pose.toStdString();
  c.start = start;
  c.end = end;
  t.clips.push_back(c);
  project_.undoStack()->push(new TimelineCommand(&project_, project_.timeline(), t, tr("Add clip %1").arg(pose)));
  timeline_->setSelected(int(t.clips.size()) - 1);
}

void MainWindow::addAnimationClip(int animation, double start) {
  const auto& anims = project_.animations();
  if (animation < 0 || animation >= int(anims.size())) return;
  const auto& a = anims[size_t(animation)];
  ft::Timeline t = project_.timeline();
  t.clips.push_back(ft::animationClip(a.name.toStdString(), a.keys, std::max(0.0, start)));
  project_.undoStack()->push(new TimelineCommand(&project_, project_.timeline(), t, tr("Add animation %1").arg(a.name)));
  timeline_->setSelected(int(t.clips.size()) - 1);
}

bool MainWindow::setClipKey(int clip, int column, int key, double weight) {
  const auto& clips = project_.timeline().clips;
  if (clip < 0 || clip >= int(clips.size()) || !clips[size_t(clip)].isAnimation()) return false;
  const ft::ClipKeys& k = clips[size_t(clip)].keys;
  if (column < 0 || column >= int(k.poses.size()) || key < 0 || key >= int(k.times.size())) return false;
  if (!(std::abs(weight) <= ft::kMaxClipWeight)) return false;
  if (k.weights[size_t(key)][size_t(column)] == weight) return true;
  ft::Timeline t = project_.timeline();
  t.clips[size_t(clip)].keys.weights[size_t(key)][size_t(column)] = weight;
  project_.undoStack()->push(new TimelineCommand(
      &project_, project_.timeline(), t,
      tr("Key %1 of %2").arg(key + 1).arg(QString::fromStdString(k.poses[size_t(column)]))));
  return true;
}

bool MainWindow::expandAnimationClip(int clip) {
  const auto& clips = project_.timeline().clips;
  if (clip < 0 || clip >= int(clips.size()) || !clips[size_t(clip)].isAnimation()) return false;
  const ft::Clip& c = clips[size_t(clip)];
  if (c.keys.poses.size() < 2) return false;
  std::vector<ft::Clip> parts;
  for (size_t col = 0; col < c.keys.poses.size(); ++col) {
    ft::Clip part = c;
    part.pose = c.pose + ": " + c.keys.poses[col];
    part.keys.poses = {c.keys.poses[col]};
    part.keys.weights.clear();
    bool moves = false;
    for (const auto& row : c.keys.weights) {
      part.keys.weights.push_back({row[col]});
      moves = moves || row[col] != 0;
    }
    // A pose the animation never moves would only be an empty lane.
    if (moves) parts.push_back(std::move(part));
  }
  if (parts.empty()) return false;
  ft::Timeline t = project_.timeline();
  t.clips.erase(t.clips.begin() + clip);
  t.clips.insert(t.clips.begin() + clip, parts.begin(), parts.end());
  project_.undoStack()->push(new TimelineCommand(&project_, project_.timeline(), t,
                                                 tr("Expand %1 per pose").arg(QString::fromStdString(c.pose))));
  timeline_->setSelected(clip);
  updateInspector();
  return true;
}

void MainWindow::selectClipKey(int column, int key) {
  const int s = timeline_->selected();
  const auto& clips = project_.timeline().clips;
  if (s < 0 || s >= int(clips.size()) || !clips[size_t(s)].isAnimation()) return;
  const ft::Clip& c = clips[size_t(s)];
  column = std::clamp(column, 0, int(c.keys.poses.size()) - 1);
  key = std::clamp(key, 0, int(c.keys.times.size()) - 1);
  timeline_->setSelectedKey(column, key);
  updateKeyEditor();
  // Show the key: the cursor goes to it when the clip plays it.
  const double t = c.timeOfKey(c.keys.times[size_t(key)]);
  if (t >= c.start - 1e-9 && t <= c.end + 1e-9) setTime(t);
}

void MainWindow::updateKeyEditor() {
  const bool was = updatingInspector_;
  updatingInspector_ = true;
  const int s = timeline_->selected();
  const auto& clips = project_.timeline().clips;
  const bool on = s >= 0 && s < int(clips.size()) && clips[size_t(s)].isAnimation();
  keysBox_->setEnabled(on);
  inspector_->setTabEnabled(1, on);
  if (on) {
    const ft::Clip& c = clips[size_t(s)];
    QStringList columns;
    for (const auto& p : c.keys.poses) columns << QString::fromStdString(p);
    QStringList shown;
    for (int i = 0; i < keyPose_->count(); ++i) shown << keyPose_->itemText(i);
    if (shown != columns) {
      keyPose_->clear();
      keyPose_->addItems(columns);
    }
    const int column = std::clamp(timeline_->selectedKeyColumn(), 0, int(columns.size()) - 1);
    const int key = std::clamp(timeline_->selectedKey(), 0, int(c.keys.times.size()) - 1);
    timeline_->setSelectedKey(column, key);
    keyPose_->setCurrentIndex(column);
    keyIndex_->setRange(1, int(c.keys.times.size()));
    keyIndex_->setValue(key + 1);
    keyTime_->setText(tr("of %1, at %2 s").arg(c.keys.times.size()).arg(c.timeOfKey(c.keys.times[size_t(key)]), 0, 'f', 3));
    keyWeight_->setValue(c.keys.weights[size_t(key)][size_t(column)]);
    expand_->setEnabled(c.keys.poses.size() > 1);
  } else {
    timeline_->setSelectedKey(-1, -1);
    keyPose_->clear();
    keyTime_->clear();
  }
  updatingInspector_ = was;
}

void MainWindow::editSelectedClip(const std::function<void(ft::Clip&)>& edit, const QString& text) {
  const int s = timeline_->selected();
  if (s < 0 || s >= int(project_.timeline().clips.size())) return;
  ft::Timeline t = project_.timeline();
  edit(t.clips[size_t(s)]);
  project_.undoStack()->push(new TimelineCommand(&project_, project_.timeline(), t, text));
}

void MainWindow::updateInspector() {
  updatingInspector_ = true;
  const int s = timeline_->selected();
  const auto& clips = project_.timeline().clips;
  const bool on = s >= 0 && s < int(clips.size());
  for (QDoubleSpinBox* w : {clipStart_, clipEnd_, clipWeight_, clipEaseIn_, clipEaseOut_}) w->setEnabled(on);
  if (on) {
    const ft::Clip& c = clips[size_t(s)];
    clipPose_->setText(c.isAnimation() ? tr("%1 (animation)").arg(QString::fromStdString(c.pose))
                                       : QString::fromStdString(c.pose));
    clipStart_->setValue(c.start);
    clipEnd_->setValue(c.end);
    clipWeight_->setValue(c.weight);
    clipEaseIn_->setValue(c.easeIn < 0 ? -1 : c.easeIn);
    clipEaseOut_->setValue(c.easeOut < 0 ? -1 : c.easeOut);
  } else {
    clipPose_->setText(tr("(none)"));
  }
  if (fps_->value() != project_.timeline().fps) fps_->setValue(project_.timeline().fps);
  updateKeyEditor();
  updatingInspector_ = false;
}

void MainWindow::setPlaying(bool on) {
  if (on == isPlaying()) return;
  if (on) {
    if (project_.timeline().duration() <= 0) return;
    playTimer_.start(int(1000 / std::max(1.0, project_.timeline().fps)));
  } else {
    playTimer_.stop();
  }
  play_->setText(on ? tr("Pause") : tr("Play"));
}

void MainWindow::tick() {
  const double fps = std::max(1.0, project_.timeline().fps);
  const double d = project_.timeline().duration();
  double t = timeline_->time() + 1 / fps;
  if (t > d + 1e-9) {
    if (loop_->isChecked()) {
      t = 0;
    } else {
      setPlaying(false);
      t = d;
    }
  }
  setTime(t);
}

// === Autosave

StartupOptions parseStartupOptions(const QStringList& arguments) {
  StartupOptions o;
  QCommandLineParser p;
  p.setApplicationDescription(QObject::tr("FaceTransfer: carry facial expressions from a base face to any face mesh."));
  const QCommandLineOption interval(QStringLiteral("autosave-interval-ms"),
                                    QObject::tr("Autosave every N ms while modified (default 30000)."),
                                    QStringLiteral("N"));
  const QCommandLineOption recover(QStringLiteral("recover"),
                                   QObject::tr("Recover a newer autosave of the project without asking."));
  p.addOption(interval);
  p.addOption(recover);
  p.addPositionalArgument(QStringLiteral("project"), QObject::tr("A .ftproj project to open."), QStringLiteral("[project]"));
  if (!p.parse(arguments)) {
    o.error = p.errorText();
    return o;
  }
  if (p.isSet(interval)) {
    bool ok = false;
    o.autosaveIntervalMs = p.value(interval).toInt(&ok);
    if (!ok || o.autosaveIntervalMs < 10) o.error = QObject::tr("--autosave-interval-ms needs a number of at least 10");
  }
  o.recover = p.isSet(recover);
  const QStringList pos = p.positionalArguments();
  if (pos.size() > 1) o.error = QObject::tr("give at most one project file");
  if (!pos.isEmpty()) o.project = pos[0];
  return o;
}

void MainWindow::start(const StartupOptions& o) {
  setAutosaveInterval(o.autosaveIntervalMs);
  recoverWithoutAsking_ = o.recover;
  if (!o.project.isEmpty()) openProject(o.project);
  QTimer::singleShot(0, this, [this] { checkForRecovery(); });
}

QString MainWindow::autosavePath() const {
  const QString p = project_.projectFile();
  if (!p.isEmpty() && !isShippedFile(p) && QFileInfo(QFileInfo(p).absolutePath()).isWritable())
    return p + QStringLiteral(".autosave");
  // No project file, or one in a folder we must not write to (the installed
  // demo): the user's data folder, keyed by the project's path so two such
  // projects do not share one autosave.
  const QString dir = QStandardPaths::writableLocation(QStandardPaths::AppLocalDataLocation);
  if (p.isEmpty()) return QDir(dir).filePath(QStringLiteral("untitled.ftproj.autosave"));
  const QByteArray key = QCryptographicHash::hash(p.toUtf8(), QCryptographicHash::Sha1).toHex().left(12);
  return QDir(dir).filePath(QStringLiteral("%1.%2.autosave").arg(QFileInfo(p).fileName(), QString::fromLatin1(key)));
}

void MainWindow::setAutosaveInterval(int ms) {
  autosaveTimer_.setInterval(ms);
  autosaveDebounce_.setInterval(std::min(ms, 3000));
}

bool MainWindow::autosaveNow() {
  if (!project_.base() && !project_.target()) return false;
  const QString path = autosavePath();
  QDir().mkpath(QFileInfo(path).absolutePath());
  try {
    nlohmann::json j = nlohmann::json::parse(project_.toJson(QFileInfo(path).absolutePath()));
    j["autosave_of"] = project_.projectFile().toStdString();
    const std::string text = j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
    ft::writeFileAtomic(path.toStdString(), [&](std::ostream& os) { os << text; });
  } catch (const std::exception& e) {
    statusBar()->showMessage(tr("Autosave failed: %1").arg(QString::fromStdString(e.what())), 6000);
    return false;
  }
  return true;
}

bool MainWindow::recoverAutosave(const QString& path) {
  try {
    std::ifstream in(path.toStdString(), std::ios::binary);
    if (!in) throw ft::InputError(path.toStdString(), "cannot open the file");
    std::ostringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    const QString of = j.is_object() ? QString::fromStdString(j.value("autosave_of", "")) : QString();
    project_.fromJson(text, path, QFileInfo(path).absolutePath());
    project_.setProjectFile(of);
    project_.setModified(true);
  } catch (const std::exception& e) {
    showError(tr("Cannot recover the autosave"), QString::fromStdString(e.what()));
    return false;
  }
  updateTitle();
  statusBar()->showMessage(tr("Recovered unsaved work from %1").arg(path), 6000);
  return true;
}

void MainWindow::checkForRecovery() {
  const QString a = autosavePath();
  if (!QFileInfo::exists(a)) return;
  const QString p = project_.projectFile();
  if (!p.isEmpty() && QFileInfo(p).lastModified() >= QFileInfo(a).lastModified()) return;
  if (prompts_ && !recoverWithoutAsking_ && QMessageBox::question(this, tr("Recover unsaved work?"),
                                        tr("An autosave newer than the project was found:\n%1\nRecover it?").arg(a)) !=
                      QMessageBox::Yes)
    return;
  recoverAutosave(a);
}

}  // namespace ftgui
