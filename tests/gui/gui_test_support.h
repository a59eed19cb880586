// Shared by the GUI tests and the screenshot driver: which data set to use.
#pragma once
#include <QDir>
#include <QFileInfo>
#include <QString>

namespace ftgui_test {

struct DataSet {
  QString name, baseMesh, shapes, baseLandmarks, targetMesh, targetLandmarks;
};

/// The demo data when it is complete, else the ICT base and dev target.
inline DataSet findData(bool preferDemo = true) {
  const QString demo = QStringLiteral(FT_SOURCE_DIR "/data/demo");
  DataSet d{QStringLiteral("demo"), demo + "/base/neutral.obj", demo + "/base/shapes",
            demo + "/base/landmarks.json", demo + "/target/neutral.obj", demo + "/target/landmarks.json"};
  bool ok = preferDemo;
  for (const QString& f : {d.baseMesh, d.shapes, d.baseLandmarks, d.targetMesh, d.targetLandmarks})
    ok = ok && QFileInfo::exists(f);
  if (ok) return d;
  const QString ict = QStringLiteral("/work/shared/data/ict");
  return {QStringLiteral("ict"), ict + "/base/neutral.obj", ict + "/base/shapes", ict + "/base/landmarks.json",
          ict + "/targets/dev_remesh_id/neutral.obj", ict + "/targets/dev_remesh_id/landmarks.json"};
}

}  // namespace ftgui_test
