# The control core: algorithms with no middleware in them (see docs/ARCHITECTURE.md).
# Every .cpp below common/ belongs to the library; headers are included as "module/name.hpp".
file(GLOB_RECURSE HOV_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(hov_core STATIC ${HOV_CORE_SOURCES})
target_include_directories(hov_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hov_core PUBLIC Eigen3::Eigen yaml-cpp spdlog::spdlog)
# Eigen: no run-time allocation checks in release, but keep asserts meaningful in debug builds.
target_compile_definitions(hov_core PUBLIC EIGEN_MPL2_ONLY)
