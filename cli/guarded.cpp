// The one place where exceptions become the documented exit codes (README "Exit codes").
#include <iostream>

#include "cli/commands.h"

namespace masonry::cli {

int guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const InvalidInput& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitInvalidInput;
  } catch (const IoError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitIo;
  } catch (const SolverError& e) {
    std::cerr << "error: solver: " << e.what() << "\n";
    return kExitSolver;
  } catch (const std::exception& e) {
    std::cerr << "error: internal: " << e.what() << "\n";
    return kExitInternal;
  }
}

}  // namespace masonry::cli
