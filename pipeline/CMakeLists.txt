# greenbody_pipeline: `greenbody run`, the end-to-end pipeline over the sibling
# executables greenbody-calibrate and greenbody-dem (run as child processes; no
# deal.II, no Ceres here).
find_package(Python3 COMPONENTS Interpreter)
# The report needs matplotlib: prefer the system python, which has it (Debian python3-matplotlib).
if(EXISTS /usr/bin/python3)
  set(GREENBODY_REPORT_PYTHON /usr/bin/python3)
else()
  set(GREENBODY_REPORT_PYTHON ${Python3_EXECUTABLE})
endif()
add_library(greenbody_pipeline STATIC pass_through.cpp pipeline.cpp subprocess.cpp)
target_include_directories(greenbody_pipeline PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(greenbody_pipeline PRIVATE
  GREENBODY_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GREENBODY_PYTHON="${GREENBODY_REPORT_PYTHON}")
target_link_libraries(greenbody_pipeline PUBLIC greenbody_common PRIVATE greenbody_warnings)

add_executable(greenbody main.cpp)
target_link_libraries(greenbody PRIVATE greenbody_pipeline greenbody_warnings)
# The pipeline runs its siblings: greenbody-dem is always needed, so it is built
# with it; greenbody-calibrate only for law.source = "calibrate" (build it too).
add_dependencies(greenbody greenbody-dem)
