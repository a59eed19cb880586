// Progress reporting and cancellation for long work (regions, matching,
// export). The callback gets a stage name and a fraction in [0,1]; returning
// false asks the work to stop, which it does by throwing ft::Cancelled.
#pragma once
#include <functional>
#include <string>

namespace ft {

using ProgressFn = std::function<bool(const std::string& stage, double fraction)>;

/// Calls fn if set; throws Cancelled when it returns false.
void report(const ProgressFn& fn, const std::string& stage, double fraction);

}  // namespace ft
