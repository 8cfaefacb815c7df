#include "cli/commands.h"

namespace semloc::cli {

void RegisterServeCommands(CLI::App& app) { (void)app; }

}  // namespace semloc::cli
