// semloc: the command-line entry point. Exit codes: 0 ok, 1 runtime failure,
// 2 bad usage or bad input, 3 a configured limit was exceeded.
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "cli/commands.h"
#include "common/error.h"

#ifndef SEMLOC_VERSION
#define SEMLOC_VERSION "unknown"
#endif

int main(int argc, char** argv) {
  // SIFT allocates and frees ~50 MB of image pyramid per frame; glibc's
  // defaults hand that back to the kernel each time and page-fault it in
  // again (~20% of a frame, docs/vision.md "Speed"). Keep freed memory in
  // the heap instead; the process then holds its peak.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  CLI::App app{
      "semloc: a reasoning service for active semantic localization.\n"
      "Qualitative facts from camera detections, plausibility rules, a particle-filter\n"
      "localizer on a metric-topological map, and an information-gain planner."};
  app.set_version_flag("--version", std::string("semloc ") + SEMLOC_VERSION);
  app.require_subcommand(1);
  app.fallthrough();

  using namespace semloc::cli;
  RegisterDemoCommands(app);
  RegisterKbCommands(app);
  RegisterQueryCommands(app);
  RegisterRulesCommands(app);
  RegisterMapCommands(app);
  RegisterImportCommands(app);
  RegisterVisionCommands(app);
  RegisterLocalizeCommands(app);
  RegisterCalibrateCommands(app);
  RegisterPlanCommands(app);
  RegisterSimCommands(app);
  RegisterServeCommands(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0 in CLI11.
    int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const semloc::Error& e) {
    std::string message = e.what();
    if (message.empty() || message.back() != '\n') message += '\n';
    std::cerr << "semloc: " << message;
    return e.exit_code();
  } catch (const std::bad_alloc&) {
    std::cerr << "semloc: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "semloc: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
