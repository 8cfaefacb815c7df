// `semloc plan`: being built (see the open issue); registers nothing yet.
#include "cli/commands.h"

namespace semloc::cli {

void RegisterPlanCommands(CLI::App& /*app*/) {}

}  // namespace semloc::cli
