#include "cli/commands.h"

namespace semloc::cli {

void RegisterRulesTestCommands(CLI::App& app) { (void)app; }

}  // namespace semloc::cli
