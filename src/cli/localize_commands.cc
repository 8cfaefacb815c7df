#include "cli/commands.h"

namespace semloc::cli {

void RegisterLocalizeCommands(CLI::App& app) { (void)app; }

}  // namespace semloc::cli
