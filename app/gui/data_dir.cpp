#include "data_dir.h"

#include <QCoreApplication>
#include <QDir>
#include <QFileInfo>

namespace ftgui {

QString dataDir() {
  const QFileInfo d(QDir(QCoreApplication::applicationDirPath()).filePath(QStringLiteral("../share/facetransfer")));
  return d.isDir() ? d.canonicalFilePath() : QString();
}

QString demoProject() {
  const QString d = dataDir();
  if (d.isEmpty()) return {};
  const QString f = QDir(d).filePath(QStringLiteral("demo.ftproj"));
  return QFileInfo::exists(f) ? f : QString();
}

bool isShippedFile(const QString& file) {
  const QString d = dataDir();
  if (d.isEmpty()) return false;
  // Canonical on both sides: the build tree reaches data/ through a symlink.
  const QFileInfo f(file);
  const QString c = f.exists() ? f.canonicalFilePath() : QFileInfo(f.absolutePath()).canonicalFilePath();
  return !c.isEmpty() && (c == d || c.startsWith(d + QLatin1Char('/')));
}

}  // namespace ftgui
