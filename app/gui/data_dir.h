// Where the app finds the files it ships beside the executable (the demo
// project and its data). Everything the window itself draws is compiled into
// resources.qrc; only these are read from disk.
#pragma once
#include <QString>

namespace ftgui {

/// `<dir of the executable>/../share/facetransfer`, canonical, or empty when
/// it does not exist. Installed, that is /usr/share/facetransfer; in a build
/// tree CMake links `<build>/share/facetransfer` to the source's data/, so the
/// same lookup works in both with no environment variable.
QString dataDir();

/// The demo project in dataDir(), or empty when it is not there.
QString demoProject();

/// True when `file` lies inside dataDir(): shipped, read-only for users, and
/// owned by the package when installed.
bool isShippedFile(const QString& file);

}  // namespace ftgui
