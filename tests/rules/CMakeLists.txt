# Conformance suite of the rule engine: every directory under conformance/
# that holds a prog.dl is one ctest test, run by run_conformance.sh through
# `semloc rules run` (see that script and README.md for the case layout).
# Cases whose outcome does not depend on facts or limits are also run
# through `semloc rules check`, which must accept or reject them the same way.
file(GLOB _rules_cases LIST_DIRECTORIES true CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/conformance/*)
list(SORT _rules_cases)
set(_runner ${CMAKE_CURRENT_SOURCE_DIR}/run_conformance.sh)
foreach(_case IN LISTS _rules_cases)
  if(IS_DIRECTORY ${_case} AND EXISTS ${_case}/prog.dl)
    get_filename_component(_name ${_case} NAME)
    semloc_add_test(NAME rules_conformance.${_name}
             COMMAND bash ${_runner} $<TARGET_FILE:semloc> ${_case})
    set_tests_properties(rules_conformance.${_name} PROPERTIES
                         TIMEOUT 90 LABELS "rules;conformance")
    if(NOT EXISTS ${_case}/expected_error.txt
       OR (NOT EXISTS ${_case}/facts AND NOT EXISTS ${_case}/args))
      semloc_add_test(NAME rules_check.${_name}
               COMMAND bash ${_runner} --check $<TARGET_FILE:semloc> ${_case})
      set_tests_properties(rules_check.${_name} PROPERTIES
                           TIMEOUT 90 LABELS "rules;conformance")
    endif()
  endif()
endforeach()
