# The control core: algorithms with no middleware in them (see docs/ARCHITECTURE.md).
# Every .cpp below common/ except middleware/ belongs to it; headers are included as "module/name.hpp".
file(GLOB_RECURSE HOV_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER HOV_CORE_SOURCES EXCLUDE REGEX "/middleware/")
add_library(hov_core STATIC ${HOV_CORE_SOURCES})
target_include_directories(hov_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(ZLIB REQUIRED)
find_library(HOV_ZSTD_LIBRARY zstd REQUIRED)
target_link_libraries(hov_core PUBLIC Eigen3::Eigen yaml-cpp spdlog::spdlog ZLIB::ZLIB ${HOV_ZSTD_LIBRARY}
                                      nlohmann_json::nlohmann_json Boost::headers)
# Eigen: no run-time allocation checks in release, but keep asserts meaningful in debug builds.
target_compile_definitions(hov_core PUBLIC EIGEN_MPL2_ONLY)
# The programs find their data directory (core/data_files.hpp) at ../HOV_DATA_SUBDIR from their own
# directory: PREFIX/share/hov_ftc when installed, BUILD/share/hov_ftc (a link to deploy/) in a build.
target_compile_definitions(hov_core PRIVATE HOV_DATA_SUBDIR="${HOV_DATA_SUBDIR}")

# The middleware layer: Fast DDS participants, typed readers and writers from named QoS profiles.
file(GLOB HOV_MIDDLEWARE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/middleware/*.cpp)
add_library(hov_middleware STATIC ${HOV_MIDDLEWARE_SOURCES})
target_include_directories(hov_middleware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# libsystemd: sd_notify(3), the keep-alive the nodes send to hov_launch or systemd (service_notify.hpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HOV_SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
# OpenSSL (libssl-dev, which libfastrtps-dev needs too): the identity files checked before Fast DDS
# reads them (identity_check.hpp).
find_package(OpenSSL REQUIRED)
target_link_libraries(hov_middleware PUBLIC hov_core hov_idl fastrtps fastcdr spdlog::spdlog CLI11::CLI11 Threads::Threads
                                            PkgConfig::HOV_SYSTEMD OpenSSL::Crypto)
