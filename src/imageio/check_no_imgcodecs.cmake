# cmake -DSEMLOC=path/to/semloc -DMODULE=path/to/semloc_imageio.so -P check_no_imgcodecs.cmake
# Fails when the semloc binary needs libopencv_imgcodecs, directly (its
# DT_NEEDED entries, readelf -d) or through any library it loads at start
# (ldd), or when the module does not (then the check itself would be blind).
foreach(var SEMLOC MODULE)
  if(NOT EXISTS "${${var}}")
    message(FATAL_ERROR "${var}=${${var}}: no such file")
  endif()
endforeach()

function(libraries_of file out_needed out_loaded)
  execute_process(COMMAND readelf -d "${file}" OUTPUT_VARIABLE dynamic RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "readelf -d ${file} failed (${rc})")
  endif()
  execute_process(COMMAND ldd "${file}" OUTPUT_VARIABLE loaded RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "ldd ${file} failed (${rc})")
  endif()
  string(REGEX MATCHALL "\\(NEEDED\\)[^\n]*" needed "${dynamic}")
  set(${out_needed} "${needed}" PARENT_SCOPE)
  set(${out_loaded} "${loaded}" PARENT_SCOPE)
endfunction()

libraries_of("${SEMLOC}" needed loaded)
string(REGEX MATCHALL "\n" lines "\n${loaded}")
list(LENGTH lines count)
math(EXPR count "${count} - 1")
message(STATUS "${SEMLOC}: ${count} libraries at start (ldd)")
if(needed MATCHES "libopencv_imgcodecs")
  message(FATAL_ERROR "${SEMLOC} needs libopencv_imgcodecs directly (readelf -d):\n${needed}")
endif()
if(loaded MATCHES "libopencv_imgcodecs")
  message(FATAL_ERROR "${SEMLOC} loads libopencv_imgcodecs at start (ldd):\n${loaded}")
endif()

libraries_of("${MODULE}" module_needed module_loaded)
if(NOT module_needed MATCHES "libopencv_imgcodecs")
  message(FATAL_ERROR "${MODULE} does not need libopencv_imgcodecs: the check above proves "
                      "nothing (readelf -d):\n${module_needed}")
endif()
