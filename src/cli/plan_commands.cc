#include "cli/commands.h"

namespace semloc::cli {

void RegisterPlanCommands(CLI::App& app) { (void)app; }

}  // namespace semloc::cli
