# greenbody_calibrate: Ceres fits of the granule material (inverse FE) and of the
# contact law (the dem implementation) to FE runs, and the law check.
find_package(Ceres 2.1 REQUIRED)
file(GLOB_RECURSE calibrate_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER calibrate_sources EXCLUDE REGEX ".*/main\\.cpp$")
add_library(greenbody_calibrate STATIC ${calibrate_sources})
target_include_directories(greenbody_calibrate PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(greenbody_calibrate PUBLIC greenbody_dem Ceres::ceres PRIVATE greenbody_warnings)
if(TARGET greenbody_fem)
  target_link_libraries(greenbody_calibrate PUBLIC greenbody_fem)  # brings deal.II along
endif()

add_executable(greenbody-calibrate main.cpp)
target_link_libraries(greenbody-calibrate PRIVATE greenbody_calibrate greenbody_warnings)
