#include "cli/commands.h"

namespace semloc::cli {

void RegisterRulesCommands(CLI::App& app) { (void)app; }

}  // namespace semloc::cli
