// How many threads the library's parallel loops use.
#pragma once

namespace ft {

/// The thread cap of the parallel loops (matching, pose transfer, the
/// registration's closest points, frame evaluation). By default it is the
/// environment variable FACETRANSFER_THREADS if set to a positive number,
/// else std::thread::hardware_concurrency().
unsigned threadCount();

/// Overrides the cap for the whole process; 0 restores the default.
void setThreadCount(unsigned n);

}  // namespace ft
