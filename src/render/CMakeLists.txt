# No imgcodecs: pictures are written through semloc_imageio (image_io.h).
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
semloc_library(render
  SOURCES belief_picture.cc
  DEPS semloc_common semloc_map semloc_imageio ${OpenCV_LIBS})
target_include_directories(semloc_render SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
semloc_test(semloc_render_test SOURCES belief_picture_test.cc DEPS semloc_render)
