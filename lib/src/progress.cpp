#include "facetransfer/progress.h"

#include "facetransfer/error.h"

namespace ft {

void report(const ProgressFn& fn, const std::string& stage, double fraction) {
  if (fn && !fn(stage, fraction)) throw Cancelled();
}

}  // namespace ft
