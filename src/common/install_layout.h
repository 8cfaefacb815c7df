// Where semloc finds the files it ships with (rules/, ontology/, data/,
// schema/). An installed semloc (`cmake --install BUILD --prefix P`) keeps
// them in P/share/semloc, beside P/bin/semloc; a semloc run from its build
// tree uses the source tree it was built from. Environment variables that
// name one folder (SEMLOC_RULES_DIR, SEMLOC_IMAGEIO_MODULE) are the callers'
// business and take precedence there.
#pragma once

#include <string>

namespace semloc {

// The running executable's folder (from /proc/self/exe); empty when the
// system does not say.
std::string ExecutableDir();

// <ExecutableDir()>/../share/semloc when that folder holds rules/, else the
// source tree semloc was built from.
std::string ShippedFilesDir();

}  // namespace semloc
