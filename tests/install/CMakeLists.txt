# `cmake --install` into a scratch prefix, then the installed semloc runs the
# demo from its own files (check_install.sh).
semloc_add_test(NAME InstalledSemlocUsesItsOwnFiles
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_install.sh ${CMAKE_BINARY_DIR})
set_tests_properties(InstalledSemlocUsesItsOwnFiles PROPERTIES TIMEOUT 120)
