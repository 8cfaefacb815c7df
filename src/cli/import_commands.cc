#include "cli/commands.h"

namespace semloc::cli {

void RegisterImportCommands(CLI::App& app) { (void)app; }

}  // namespace semloc::cli
