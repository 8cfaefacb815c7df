#include "cli/commands.h"

namespace semloc::cli {

void RegisterDemoCommands(CLI::App& app) { (void)app; }

}  // namespace semloc::cli
