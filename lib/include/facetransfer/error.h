// Errors the core reports. One type for bad input, which always names the
// file (or "<input>") and the offending element, so the CLI can print one
// line and the app can show one dialog.
#pragma once
#include <stdexcept>
#include <string>

namespace ft {

/// Bad or unusable input: a file that cannot be read, a landmark out of range,
/// a mesh the method cannot work on. what() is "<file>: <problem>".
class InputError : public std::runtime_error {
public:
  InputError(const std::string& file, const std::string& problem)
      : std::runtime_error(file.empty() ? problem : file + ": " + problem),
        file_(file), problem_(problem) {}
  const std::string& file() const { return file_; }
  const std::string& problem() const { return problem_; }

private:
  std::string file_, problem_;
};

/// A numerical step failed (a singular fit, a factorization that did not converge).
class NumericalError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// Raised from inside long work when the caller's progress callback asked to stop.
class Cancelled : public std::runtime_error {
public:
  Cancelled() : std::runtime_error("cancelled") {}
};

}  // namespace ft
