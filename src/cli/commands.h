// The `semloc` command line: each group of subcommands registers itself on
// the root CLI::App. A command's callback does its work and throws
// semloc::Error on failure; main() maps the error's kind to the exit code.
#pragma once

#include <CLI/CLI.hpp>

namespace semloc::cli {

void RegisterKbCommands(CLI::App& app);         // kb init | load | dump
void RegisterQueryCommands(CLI::App& app);      // query, explain
void RegisterRulesCommands(CLI::App& app);      // rules run | check | explain
void RegisterMapCommands(CLI::App& app);        // map check, filter
void RegisterImportCommands(CLI::App& app);     // import mrclam
void RegisterVisionCommands(CLI::App& app);     // models train, detect
void RegisterLocalizeCommands(CLI::App& app);   // localize, context
void RegisterCalibrateCommands(CLI::App& app);  // calibrate
void RegisterPlanCommands(CLI::App& app);       // plan
void RegisterSimCommands(CLI::App& app);        // sim
void RegisterServeCommands(CLI::App& app);      // serve
void RegisterDemoCommands(CLI::App& app);       // demo

}  // namespace semloc::cli
