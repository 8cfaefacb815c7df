#include "cli/commands.h"

namespace semloc::cli {

void RegisterKbCommands(CLI::App& app) { (void)app; }

}  // namespace semloc::cli
