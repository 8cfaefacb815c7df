#include "cli/commands.h"

namespace semloc::cli {

void RegisterMapCommands(CLI::App& app) { (void)app; }

}  // namespace semloc::cli
