#include "project.h"

#include "project_file.h"

#include "facetransfer/error.h"
#include "facetransfer/io.h"
#include "facetransfer/livelink.h"
#include "facetransfer/obj_sequence.h"

#include <QDir>
#include <QFileInfo>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace ftgui {

using nlohmann::json;

namespace {
const char* const kFormat = "facetransfer-project/1";

// One line per point, in the words of METHOD.md §1; right/left are the subject's.
const char* const kHints[kPointCount] = {
    "Scale point: middle of the forehead, at about eyebrow height",
    "Scale point: lowest point of the chin",
    "Outer end of the subject's right eyebrow (viewer's left)",
    "Inner end of the subject's right eyebrow, next to the nose bridge",
    "Outer end of the subject's left eyebrow (viewer's right)",
    "Inner end of the subject's left eyebrow, next to the nose bridge",
    "Middle of the subject's right upper eyelid",
    "Middle of the subject's right lower eyelid",
    "Middle of the subject's left upper eyelid",
    "Middle of the subject's left lower eyelid",
    "Subject's right cheek, below the eye, beside the nostril",
    "Subject's left cheek, below the eye, beside the nostril",
    "Tip of the nose",
    "Middle of the upper lip edge",
    "Middle of the lower lip edge",
    "Front of the chin, below the lower lip",
};

QString readText(const QString& path) {
  std::ifstream in(path.toStdString(), std::ios::binary);
  if (!in) throw ft::InputError(path.toStdString(), "cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return QString::fromStdString(ss.str());
}

QString relativeOrEmpty(const QDir& dir, const QString& path) {
  return path.isEmpty() ? QString() : dir.relativeFilePath(path);
}

// A weight-driven sequence's keys over the columns `keep` says (in base
// order); the poses it never moves are left out unless kept.
ft::ClipKeys clipKeys(const ft::Sequence& seq, const std::vector<std::string>& poseNames, std::vector<char> keep) {
  keep.resize(poseNames.size(), 0);
  for (const auto& row : seq.weights)
    for (size_t p = 0; p < row.size() && p < keep.size(); ++p)
      if (row[p] != 0) keep[p] = 1;
  ft::ClipKeys k;
  k.times = seq.times;
  k.step = seq.interpolation == ft::Sequence::Interpolation::Step;
  std::vector<size_t> cols;
  for (size_t p = 0; p < keep.size(); ++p)
    if (keep[p]) cols.push_back(p), k.poses.push_back(poseNames[p]);
  for (const auto& row : seq.weights) {
    std::vector<double> r;
    r.reserve(cols.size());
    for (size_t c : cols) r.push_back(c < row.size() ? row[c] : 0.0);
    k.weights.push_back(std::move(r));
  }
  // Times from the animation's start: a take recorded from 12.5 s still
  // starts where its clip starts.
  if (!k.times.empty()) {
    const double t0 = k.times.front();
    for (double& t : k.times) t -= t0;
  }
  return k;
}

QString resolve(const QString& baseDir, const std::string& p) {
  if (p.empty()) return {};
  QString q = QString::fromStdString(p);
  return QFileInfo(q).isAbsolute() ? QDir::cleanPath(q) : QDir::cleanPath(QDir(baseDir).filePath(q));
}
}  // namespace

QString pointName(int p) {
  if (p == 0) return QStringLiteral("forehead");
  if (p == 1) return QStringLiteral("chin (scale)");
  return QString::fromLatin1(ft::kLandmarkNames[p - 2]);
}

QString pointLabel(int p) {
  if (p == 0) return QStringLiteral("F");
  if (p == 1) return QStringLiteral("C");
  return QString::number(p - 1);
}

QString pointHint(int p) { return QString::fromLatin1(kHints[p]); }

PointArray toPoints(const ft::Landmarks& l) {
  PointArray p;
  p[0] = l.forehead;
  p[1] = l.chin;
  for (int i = 0; i < ft::kLandmarkCount; ++i) p[2 + i] = l.vertex[i];
  return p;
}

ft::Landmarks fromPoints(const PointArray& p, const std::string& meshName) {
  ft::Landmarks l;
  l.mesh = meshName;
  l.forehead = p[0];
  l.chin = p[1];
  for (int i = 0; i < ft::kLandmarkCount; ++i) l.vertex[i] = p[2 + i];
  return l;
}

QStringList landmarkWarnings(const PointArray& pts, const ft::Points& pos) {
  QStringList out;
  const int n = int(pos.size());
  auto valid = [&](int p) { return pts[p] >= 0 && pts[p] < n; };
  // A scale point may share a vertex with a landmark (the chin often does);
  // two landmarks, or the two scale points, may not.
  for (int a = 0; a < kPointCount; ++a)
    for (int b = a + 1; b < kPointCount; ++b)
      if (valid(a) && valid(b) && pts[a] == pts[b] && !(a < 2 && b >= 2))
        out << QObject::tr("%1 and %2 are on the same vertex %3")
                   .arg(pointName(a), pointName(b)).arg(pts[a]);

  // Right/left pairs (point indices): eyebrows, eyelids, cheeks.
  const int pairs[][2] = {{2, 4}, {3, 5}, {6, 8}, {7, 9}, {10, 11}};
  const int midline[] = {0, 1, 12, 13, 14, 15};
  ft::Vec3 mid = ft::Vec3::Zero();
  int midCount = 0;
  for (int p : midline)
    if (valid(p)) mid += pos[pts[p]], ++midCount;
  if (midCount == 0) return out;
  mid /= midCount;
  for (const auto& pr : pairs) {
    // The subject's left direction from the *other* pairs, so one swapped
    // pair cannot hide itself; +x when there is nothing else to go by.
    ft::Vec3 axis = ft::Vec3::Zero();
    for (const auto& o : pairs)
      if (&o != &pr && valid(o[0]) && valid(o[1])) axis += pos[pts[o[1]]] - pos[pts[o[0]]];
    if (axis.norm() < 1e-12) axis = ft::Vec3::UnitX();
    for (int side = 0; side < 2; ++side) {
      const int p = pr[side];
      if (!valid(p)) continue;
      const double s = (pos[pts[p]] - mid).dot(axis);
      if ((side == 0 && s > 0) || (side == 1 && s < 0))
        out << QObject::tr("%1 lies on the subject's %2 side of the midline")
                   .arg(pointName(p), side == 0 ? QObject::tr("left") : QObject::tr("right"));
    }
  }

  // Upper above lower, along the forehead - chin direction: swapped lids or
  // lips would make the transfer close an eye by opening it.
  if (valid(0) && valid(1)) {
    const ft::Vec3 up = pos[pts[0]] - pos[pts[1]];
    const int upperLower[][2] = {{2 + ft::lm::UpperRightEyelid, 2 + ft::lm::LowerRightEyelid},
                                 {2 + ft::lm::UpperLeftEyelid, 2 + ft::lm::LowerLeftEyelid},
                                 {2 + ft::lm::UpperLip, 2 + ft::lm::LowerLip}};
    for (const auto& ul : upperLower)
      if (valid(ul[0]) && valid(ul[1]) && (pos[pts[ul[0]]] - pos[pts[ul[1]]]).dot(up) < 0)
        out << QObject::tr("%1 is below %2: are they swapped?").arg(pointName(ul[0]), pointName(ul[1]));
  }
  return out;
}

Project::Project(QObject* parent) : QObject(parent) {
  points_[0].fill(-1);
  points_[1].fill(-1);
  connect(&undo_, &QUndoStack::indexChanged, this, [this] { setModified(true); });
}

const ft::Mesh* Project::mesh(Model m) const {
  if (m == Model::Base) return base_ ? &base_->neutral : nullptr;
  return target_.get();
}

std::vector<std::string> Project::poseNames() const {
  std::vector<std::string> names;
  if (base_)
    for (const auto& p : base_->poses) names.push_back(p.name);
  return names;
}

// === Reading (no document touched: safe on a worker)

namespace {

QString uniqueName(const std::vector<Project::Animation>& taken, const QString& wanted) {
  auto used = [&](const QString& n) {
    for (const auto& a : taken)
      if (a.name == n) return true;
    return false;
  };
  QString name = wanted;
  for (int k = 2; used(name); ++k) name = QStringLiteral("%1 (%2)").arg(wanted).arg(k);
  return name;
}

std::vector<std::string> namesOf(const ft::BaseModel& b, size_t count) {
  std::vector<std::string> names;
  for (size_t k = 0; k < count && k < b.poses.size(); ++k) names.push_back(b.poses[k].name);
  return names;
}

// A Live Link take's channels matched to the base's own poses (not the
// frames of an OBJ sequence).
Project::Animation liveLinkAnimation(const QString& csv, double fps, const std::vector<std::string>& names,
                                     QStringList* notes) {
  const std::string file = csv.toStdString();
  const ft::LiveLinkTake take = ft::readLiveLinkCsv(file, fps);
  const ft::ChannelMapping m = ft::mapChannels(take.channels, names);
  if (m.mappedCount() == 0)
    throw ft::InputError(file, "none of its " + std::to_string(take.channels.size()) +
                                   " channels matches a pose of the base");
  if (take.times.empty()) throw ft::InputError(file, "the take has no rows");
  const ft::Sequence seq = ft::liveLinkSequence(take, m, names.size());
  std::vector<char> keep(names.size(), 0);
  for (const auto& ps : m.poses)
    for (int p : ps) keep[size_t(p)] = 1;
  Project::Animation a;
  a.name = QFileInfo(csv).completeBaseName();
  a.kind = QStringLiteral("livelink");
  a.source = QFileInfo(csv).absoluteFilePath();
  a.fps = fps;
  a.keys = clipKeys(seq, names, keep);
  if (notes) {
    auto list = [](const std::vector<std::string>& v) {
      QStringList l;
      for (const auto& x : v) l << QString::fromStdString(x);
      return l.join(QStringLiteral(", "));
    };
    *notes << QObject::tr("%1 of %2 channels drive poses").arg(m.mappedCount()).arg(take.channels.size());
    if (!m.unmapped.empty())
      *notes << QObject::tr("%1 channel(s) match no pose and are dropped: %2").arg(m.unmapped.size()).arg(list(m.unmapped));
    if (!m.rotations.empty()) *notes << QObject::tr("head and eye rotations ignored: %1").arg(list(m.rotations));
  }
  return a;
}

// The frames of an OBJ sequence as key poses appended to `base`, and the
// animation that blends them.
Project::Animation objSequenceAnimation(const QString& dir, double fps, ft::BaseModel& base, QStringList* notes) {
  const std::string folder = dir.toStdString();
  const ft::ObjSequenceFolder f = ft::scanObjSequence(folder);
  if (f.files.size() > size_t(Project::kMaxObjSequenceFrames))
    throw ft::InputError(folder, std::to_string(f.files.size()) + " frames: the app takes at most " +
                                     std::to_string(Project::kMaxObjSequenceFrames) +
                                     " (the CLI's --base-obj-seq takes any number)");
  const double rate = fps > 0 ? fps : f.manifestFps > 0 ? f.manifestFps : 30;
  // Frames move away from the base neutral, so the first may already be an expression.
  const ft::Sequence seq = ft::readObjSequence(f, base.neutral.positions, rate);
  ft::ClipKeys keys;
  keys.times = seq.times;
  for (size_t k = 0; k < seq.positions.size(); ++k) {
    ft::Pose pose;
    pose.name = QFileInfo(QString::fromStdString(f.files[k])).completeBaseName().toStdString();
    if (base.poseIndex(pose.name) >= 0)
      throw ft::InputError(f.files[k], "its name '" + pose.name + "' is already a pose of the base (imported twice?)");
    pose.displacement.resize(seq.positions[k].size());
    for (size_t v = 0; v < pose.displacement.size(); ++v)
      pose.displacement[v] = seq.positions[k][v] - base.neutral.positions[v];
    keys.poses.push_back(pose.name);
    base.poses.push_back(std::move(pose));
  }
  // Frame k is weight 1 on its own key pose: linear blending between keys
  // is then linear blending between frames, as the CLI plays them.
  for (size_t k = 0; k < keys.poses.size(); ++k) {
    std::vector<double> row(keys.poses.size(), 0.0);
    row[k] = 1;
    keys.weights.push_back(std::move(row));
  }
  if (!keys.times.empty()) {
    const double t0 = keys.times.front();
    for (double& t : keys.times) t -= t0;
  }
  Project::Animation a;
  a.name = QString::fromStdString(f.name);
  a.kind = QStringLiteral("obj_sequence");
  a.source = QFileInfo(dir).absoluteFilePath();
  a.fps = rate;
  a.keys = std::move(keys);
  if (notes) {
    *notes << QObject::tr("%1 frames at %2 fps").arg(f.files.size()).arg(rate);
    if (f.missingCount)
      *notes << QObject::tr("%1 frame number(s) missing between %2 and %3: the frames around them are blended")
                    .arg(f.missingCount).arg(f.frames.front()).arg(f.frames.back());
  }
  return a;
}

}  // namespace

Project::BaseRead Project::readBase(const QString& path, const QString& shapesDir) {
  BaseRead r;
  auto model = std::make_shared<ft::BaseModel>(ft::loadBase(path.toStdString(), shapesDir.toStdString()));
  // The base glTF's own weight animations are there from the start.
  const std::vector<std::string> names = namesOf(*model, model->poses.size());
  for (const auto& seq : model->sequences) {
    if (!seq.weightDriven() || seq.times.empty()) continue;
    Animation a;
    a.name = uniqueName(r.animations, seq.name.empty() ? QStringLiteral("animation") : QString::fromStdString(seq.name));
    a.kind = QStringLiteral("gltf");
    a.keys = clipKeys(seq, names, {});
    if (!a.keys.poses.empty()) r.animations.push_back(std::move(a));
  }
  r.model = std::move(model);
  r.path = QFileInfo(path).absoluteFilePath();
  r.shapesDir = shapesDir.isEmpty() ? QString() : QFileInfo(shapesDir).absoluteFilePath();
  return r;
}

std::shared_ptr<const ft::Mesh> Project::readTarget(const QString& path) {
  return std::make_shared<const ft::Mesh>(ft::readMesh(path.toStdString()));
}

std::shared_ptr<const Project::GroundTruth> Project::readGroundTruth(const QString& dir, const ft::Mesh& target) {
  auto gt = std::make_shared<GroundTruth>();
  gt->evalCase = ft::loadTruthFolder(dir.toStdString(), target.positions);
  for (const auto& name : gt->evalCase.expressions) gt->shapes[name] = gt->evalCase.truth(name);
  return gt;
}

Project::ObjSequenceRead Project::readObjSequence(const QString& dir, double fps,
                                                  std::shared_ptr<const ft::BaseModel> base,
                                                  std::shared_ptr<const ft::TransferSetup> setup,
                                                  std::shared_ptr<const std::vector<ft::Points>> transferred) {
  if (!base) throw ft::InputError(dir.toStdString(), "open a base before an OBJ sequence of it");
  ObjSequenceRead r;
  r.against = base;
  auto model = std::make_shared<ft::BaseModel>(*base);
  const size_t before = model->poses.size();
  r.animation = objSequenceAnimation(dir, fps, *model, &r.notes);
  // With a setup the new frames are transferred here too, off the UI thread.
  if (setup && transferred && transferred->size() == before) {
    auto poses = std::make_shared<std::vector<ft::Points>>(*transferred);
    for (size_t k = before; k < model->poses.size(); ++k)
      poses->push_back(setup->transferDisplacement(model->poses[k].displacement));
    r.transferred = std::move(poses);
  }
  r.model = std::move(model);
  return r;
}

std::shared_ptr<const Project::Contents> Project::readJson(const std::string& text, const QString& file,
                                                           const QString& baseDir) {
  const std::string f = file.toStdString();
  auto c = std::make_shared<Contents>();
  c->file = parseProjectFile(text, f);
  c->points[0].fill(-1);
  c->points[1].fill(-1);
  const ProjectFile& pf = c->file;
  try {
    std::shared_ptr<ft::BaseModel> base;
    const QString basePath = resolve(baseDir, pf.baseMesh);
    if (!basePath.isEmpty()) {
      BaseRead b = readBase(basePath, resolve(baseDir, pf.baseShapes));
      base = std::make_shared<ft::BaseModel>(*b.model);
      c->basePath = b.path;
      c->shapesDir = b.shapesDir;
      c->animations = std::move(b.animations);
      c->keyPoseStart = int(base->poses.size());
      if (!pf.baseLandmarks.empty()) c->points[0] = toPoints(ft::parseLandmarks(pf.baseLandmarks, f, base->neutral));
    }
    for (const auto& a : pf.baseAnimations) {
      if (!base) throw ft::InputError(f, "base animations without a base mesh");
      const QString path = resolve(baseDir, a.path);
      Animation an = a.kind == "livelink"
                         ? liveLinkAnimation(path, a.fps > 0 ? a.fps : 60, namesOf(*base, size_t(c->keyPoseStart)), nullptr)
                         : objSequenceAnimation(path, a.fps, *base, nullptr);
      an.name = uniqueName(c->animations, an.name);
      c->animations.push_back(std::move(an));
    }
    c->base = std::move(base);
    const QString targetPath = resolve(baseDir, pf.targetMesh);
    if (!targetPath.isEmpty()) {
      c->target = readTarget(targetPath);
      c->targetPath = QFileInfo(targetPath).absoluteFilePath();
      if (!pf.targetLandmarks.empty()) c->points[1] = toPoints(ft::parseLandmarks(pf.targetLandmarks, f, *c->target));
      if (!pf.targetTruth.empty()) {
        c->truthDir = QFileInfo(resolve(baseDir, pf.targetTruth)).absoluteFilePath();
        c->truth = readGroundTruth(c->truthDir, *c->target);
      }
    }
  } catch (const ft::InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw ft::InputError(f, e.what());
  }
  return c;
}

std::shared_ptr<const Project::Contents> Project::readProjectFile(const QString& projectFile) {
  const QString abs = QFileInfo(projectFile).absoluteFilePath();
  return readJson(readText(abs).toStdString(), abs, QFileInfo(abs).absolutePath());
}

// === Adopting (UI thread)

void Project::loadBase(const QString& path, const QString& shapesDir) { adoptBase(readBase(path, shapesDir)); }

void Project::adoptBase(BaseRead b) {
  base_ = std::move(b.model);
  keyPoseStart_ = int(base_->poses.size());
  animations_ = std::move(b.animations);
  basePath_ = b.path;
  shapesDir_ = b.shapesDir;
  points_[0].fill(-1);
  setup_.reset();
  transferred_ = std::make_shared<std::vector<ft::Points>>();
  emit baseChanged();
  emit animationsChanged();
  emit landmarksChanged(Model::Base);
  emit setupChanged();
  markEdited();
}

QStringList Project::importLiveLink(const QString& csv, double fps) {
  if (!base_) throw ft::InputError(csv.toStdString(), "open a base before a Live Link take");
  QStringList notes;
  Animation a = liveLinkAnimation(csv, fps, namesOf(*base_, size_t(keyPoseStart_)), &notes);
  a.name = uniqueName(animations_, a.name);
  animations_.push_back(std::move(a));
  emit animationsChanged();
  markEdited();
  return notes;
}

QStringList Project::importObjSequence(const QString& dir, double fps) {
  return adoptObjSequence(readObjSequence(dir, fps, base_, setup_, transferred_));
}

QStringList Project::adoptObjSequence(ObjSequenceRead r) {
  if (!base_ || r.against != base_)
    throw ft::InputError(r.animation.source.toStdString(), "the base changed while the sequence was read: import it again");
  const bool hadSetup = setup_ != nullptr;
  base_ = std::move(r.model);
  if (hadSetup && r.transferred) transferred_ = std::move(r.transferred);
  r.animation.name = uniqueName(animations_, r.animation.name);
  animations_.push_back(std::move(r.animation));
  emit posesChanged();
  emit animationsChanged();
  if (hadSetup) emit setupChanged();
  markEdited();
  return r.notes;
}

void Project::loadTarget(const QString& path) { adoptTarget(readTarget(path), path); }

void Project::adoptTarget(std::shared_ptr<const ft::Mesh> mesh, const QString& path) {
  target_ = std::move(mesh);
  targetPath_ = QFileInfo(path).absoluteFilePath();
  points_[1].fill(-1);
  setup_.reset();
  transferred_ = std::make_shared<std::vector<ft::Points>>();
  // The truth was the old target's. Announced after targetChanged, so that
  // listeners already see the new mesh.
  const bool hadTruth = truth_ || !truthDir_.isEmpty();
  truth_.reset();
  truthDir_.clear();
  emit targetChanged();
  emit landmarksChanged(Model::Target);
  emit setupChanged();
  if (hadTruth) emit groundTruthChanged();
  markEdited();
}

void Project::loadGroundTruth(const QString& dir) {
  if (!target_) throw ft::InputError(dir.toStdString(), "open the target before its ground truth");
  adoptGroundTruth(readGroundTruth(dir, *target_), dir);
}

void Project::adoptGroundTruth(std::shared_ptr<const GroundTruth> truth, const QString& dir) {
  truth_ = std::move(truth);
  truthDir_ = QFileInfo(dir).absoluteFilePath();
  emit groundTruthChanged();
  markEdited();
}

void Project::clearGroundTruth() {
  if (!truth_ && truthDir_.isEmpty()) return;
  truth_.reset();
  truthDir_.clear();
  emit groundTruthChanged();
}

const ft::Points* Project::truthOf(const std::string& name) const {
  if (!truth_) return nullptr;
  const auto it = truth_->shapes.find(name);
  return it == truth_->shapes.end() ? nullptr : &it->second;
}

void Project::setPoint(Model m, int p, int vertex) {
  if (points_[int(m)][p] == vertex) return;
  points_[int(m)][p] = vertex;
  emit landmarksChanged(m);
  markEdited();
}

void Project::setPoints(Model m, const PointArray& pts) {
  points_[int(m)] = pts;
  emit landmarksChanged(m);
  markEdited();
}

ft::Landmarks Project::landmarks(Model m) const {
  const ft::Mesh* me = mesh(m);
  return fromPoints(points_[int(m)], me ? QFileInfo(QString::fromStdString(me->name)).fileName().toStdString() : "");
}

bool Project::landmarksComplete(Model m) const {
  for (int v : points_[int(m)])
    if (v < 0) return false;
  return mesh(m) != nullptr;
}

void Project::setSettings(const ft::Settings& s) {
  settings_ = s;
  emit settingsChanged();
  markEdited();
}

void Project::setTimeline(const ft::Timeline& t) {
  timeline_ = t;
  emit timelineChanged();
  markEdited();
}

void Project::setSetup(std::shared_ptr<const ft::TransferSetup> s, std::vector<ft::Points> poses) {
  setup_ = std::move(s);
  transferred_ = std::make_shared<const std::vector<ft::Points>>(std::move(poses));
  emit setupChanged();
}

void Project::setModified(bool m) {
  if (modified_ == m) return;
  modified_ = m;
  emit modifiedChanged(m);
}

void Project::markEdited() {
  setModified(true);
  emit edited();
}

// A new document: no setup, no undo history, and every view told.
void Project::startAfresh() {
  setup_.reset();
  transferred_ = std::make_shared<std::vector<ft::Points>>();
  undo_.clear();
  emit baseChanged();
  emit animationsChanged();
  emit targetChanged();
  emit landmarksChanged(Model::Base);
  emit landmarksChanged(Model::Target);
  emit settingsChanged();
  emit timelineChanged();
  emit setupChanged();
}

void Project::clear() {
  projectFile_.clear();
  basePath_.clear();
  shapesDir_.clear();
  targetPath_.clear();
  clearGroundTruth();
  base_.reset();
  target_.reset();
  keyPoseStart_ = 0;
  animations_.clear();
  points_[0].fill(-1);
  points_[1].fill(-1);
  settings_ = ft::Settings{};
  timeline_ = ft::Timeline{};
  startAfresh();
  setModified(false);
}

std::string Project::toJson(const QString& relativeTo) const {
  const QDir dir(relativeTo);
  json j;
  j["format"] = kFormat;
  j["base"] = {{"mesh", relativeOrEmpty(dir, basePath_).toStdString()},
               {"shapes", relativeOrEmpty(dir, shapesDir_).toStdString()}};
  j["target"] = {{"mesh", relativeOrEmpty(dir, targetPath_).toStdString()}};
  // Embedded in the core's own formats so a project's parts can be cut out
  // and used with the CLI as they are.
  if (base_) j["base"]["landmarks"] = json::parse(ft::landmarksToJson(landmarks(Model::Base)));
  if (target_) j["target"]["landmarks"] = json::parse(ft::landmarksToJson(landmarks(Model::Target)));
  if (!truthDir_.isEmpty()) j["target"]["truth"] = relativeOrEmpty(dir, truthDir_).toStdString();
  // Imported animations are read again on opening (an OBJ sequence's
  // frames are poses the timeline refers to); the glTF's own come with it.
  json anims = json::array();
  for (const auto& a : animations_)
    if (!a.source.isEmpty())
      anims.push_back({{a.kind.toStdString(), relativeOrEmpty(dir, a.source).toStdString()}, {"fps", a.fps}});
  if (!anims.empty()) j["base"]["animations"] = anims;
  const auto& s = settings_;
  j["settings"] = {{"method", ft::toString(s.method)},
                   {"radius", s.cluster.radius},
                   {"a", s.cluster.a},
                   {"b", s.cluster.b},
                   {"p", s.cluster.p},
                   {"match", ft::toString(s.match)},
                   {"geodesic", ft::toString(s.geodesic)},
                   {"eyelid_correction", s.eyelidCorrection},
                   {"smooth_depth", s.smoothDepth}};
  j["timeline"] = json::parse(ft::timelineToJson(timeline_));
  return j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

void Project::fromJson(const std::string& text, const QString& file, const QString& baseDir) {
  adopt(*readJson(text, file, baseDir), QString());
}

void Project::adopt(const Contents& c, const QString& projectFile) {
  projectFile_ = projectFile;
  basePath_ = c.basePath;
  shapesDir_ = c.shapesDir;
  targetPath_ = c.targetPath;
  truthDir_ = c.truthDir;
  base_ = c.base;
  keyPoseStart_ = c.keyPoseStart;
  animations_ = c.animations;
  target_ = c.target;
  points_[0] = c.points[0];
  points_[1] = c.points[1];
  truth_ = c.truth;
  settings_ = c.file.settings ? *c.file.settings : ft::Settings{};
  timeline_ = c.file.timeline ? *c.file.timeline : ft::Timeline{};
  // Everything is in place before anyone hears of it.
  startAfresh();
  emit groundTruthChanged();
  markEdited();
}

void Project::open(const QString& projectFile) {
  const QString abs = QFileInfo(projectFile).absoluteFilePath();
  adopt(*readProjectFile(abs), abs);
  setModified(false);
}

void Project::save(const QString& projectFile) {
  const QString abs = QFileInfo(projectFile).absoluteFilePath();
  const std::string text = toJson(QFileInfo(abs).absolutePath());
  ft::writeFileAtomic(abs.toStdString(), [&](std::ostream& os) { os << text; });
  projectFile_ = abs;
  setModified(false);
}

}  // namespace ftgui
