# Image files (image_io.h): semloc_imageio, linked by every stage that reads or
# writes images, knows no codec; it dlopen()s the module semloc_imageio.so, the
# only target linked with libopencv_imgcodecs, on first use. This keeps the
# ~115 libraries imgcodecs brings (and their start-up cost) out of `semloc`.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)

add_library(semloc_imageio_module MODULE image_module.cc)
target_include_directories(semloc_imageio_module PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_include_directories(semloc_imageio_module SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(semloc_imageio_module PRIVATE opencv_core opencv_imgcodecs)
# build/<preset>/lib/semloc_imageio.so: found as <exe dir>/../lib by bin/semloc.
set_target_properties(semloc_imageio_module PROPERTIES
  PREFIX ""
  OUTPUT_NAME semloc_imageio
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

semloc_library(imageio SOURCES image_io.cc DEPS semloc_common opencv_core ${CMAKE_DL_LIBS})
target_include_directories(semloc_imageio SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(semloc_imageio PRIVATE
  SEMLOC_IMAGEIO_BUILD_PATH="$<TARGET_FILE:semloc_imageio_module>")
# Whatever links semloc_imageio gets the module built too.
add_dependencies(semloc_imageio semloc_imageio_module)

semloc_test(semloc_imageio_test SOURCES image_io_test.cc
  DEPS semloc_imageio semloc_test_support)
target_compile_definitions(semloc_imageio_test PRIVATE
  SEMLOC_IMAGEIO_MODULE_PATH="$<TARGET_FILE:semloc_imageio_module>")

# The point of the module: `semloc` and the libraries it loads at start do not
# include libopencv_imgcodecs (the script also checks that the module does, so
# the check can tell the two apart).
semloc_add_test(NAME ImageIoSemlocStartsWithoutCodecs
  COMMAND ${CMAKE_COMMAND} -DSEMLOC=$<TARGET_FILE:semloc>
          -DMODULE=$<TARGET_FILE:semloc_imageio_module>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_imgcodecs.cmake)
