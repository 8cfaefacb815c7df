// `semloc sim`: being built (see the open issue); registers nothing yet.
#include "cli/commands.h"

namespace semloc::cli {

void RegisterSimCommands(CLI::App& /*app*/) {}

}  // namespace semloc::cli
