#pragma once
// Typed errors (PMP style). Bad input and I/O throw; numerical outcomes are data in results.
#include <stdexcept>
#include <string>

namespace masonry {

/// Malformed or inconsistent input (scene, mesh, form diagram). CLI exit code 3.
class InvalidInput : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A file cannot be read or written. CLI exit code 4.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A solver cannot continue (e.g. CHOLMOD reports a non-SPD matrix). CLI exit code 5.
class SolverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Documented process exit codes of the `masonry` CLI.
enum ExitCode : int {
  kExitOk = 0,
  kExitInternal = 1,      // unexpected exception (a bug)
  kExitUsage = 2,         // bad command line
  kExitInvalidInput = 3,  // InvalidInput
  kExitIo = 4,            // IoError
  kExitSolver = 5,        // SolverError
  kExitStrict = 6,        // --strict and the result is not a converged self-supporting network
  kExitCollapsed = 7,     // --fail-on-collapse and the structure did not stand
};

}  // namespace masonry
