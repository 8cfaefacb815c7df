// Error: the one exception type that crosses stage boundaries.
//
// Every stage reports bad input and runtime failures by throwing Error with a
// Kind; the CLI maps the kind to the process exit code (DESIGN: 0 ok, 1 runtime
// failure, 2 bad usage or bad input, 3 a configured limit was exceeded) and
// prints what(). Messages are complete sentences a user can act on; where the
// error comes from a file they start with "file:line:col: ".
#pragma once

#include <stdexcept>
#include <string>

namespace semloc {

class Error : public std::runtime_error {
 public:
  enum class Kind {
    kRuntime = 1,  // the tool failed (I/O, a corrupt database, a bug)
    kInput = 2,    // bad usage or bad input: the user can fix it
    kLimit = 3,    // a configured limit (tuples, iterations, time) was hit
  };

  Error(Kind kind, std::string message) : std::runtime_error(std::move(message)), kind_(kind) {}

  Kind kind() const { return kind_; }
  int exit_code() const { return static_cast<int>(kind_); }

 private:
  Kind kind_;
};

// An input error that may go away by itself: a resource another process holds
// (a knowledge base locked by another writer). The CLI treats it as any input
// error (exit 2); the service answers 503 with Retry-After, since the same
// request may succeed later.
class BusyError : public Error {
 public:
  explicit BusyError(std::string message) : Error(Kind::kInput, std::move(message)) {}
};

// Shorthands for the common kinds.
[[noreturn]] void ThrowInput(std::string message);
[[noreturn]] void ThrowRuntime(std::string message);
[[noreturn]] void ThrowLimit(std::string message);

}  // namespace semloc
