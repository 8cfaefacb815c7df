#include "cli/commands.h"

namespace semloc::cli {

void RegisterQueryCommands(CLI::App& app) { (void)app; }

}  // namespace semloc::cli
