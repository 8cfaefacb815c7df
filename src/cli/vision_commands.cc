#include "cli/commands.h"

namespace semloc::cli {

void RegisterVisionCommands(CLI::App& app) { (void)app; }

}  // namespace semloc::cli
