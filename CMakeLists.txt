cmake_minimum_required(VERSION 3.22)
project(gppc VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GPPC_BUILD_CLI "Build the gppc command-line tool (needs PCL, OpenCV, CLI11, yaml-cpp)" ON)
option(GPPC_BUILD_TESTS "Build the GoogleTest suites" ON)
option(GPPC_BUILD_BENCH "Build the benchmarks (needs Google Benchmark, PCL, OpenCV)" OFF)
option(GPPC_BUILD_ROS "Build the ROS 1 node when roscpp, sensor_msgs and visualization_msgs are found" ON)
option(GPPC_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)

function(gppc_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
  if(GPPC_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# --- core library: the method, plain Eigen types, no PCL, no ROS, never prints -------------
add_library(gppc
  src/config.cpp
  src/cpu_features.cpp
  src/ground_plane.cpp
  src/projection.cpp
  src/grid_map.cpp
  src/rasterize_above_ground.cpp
  src/scan_surface.cpp
  src/body_model.cpp
  src/template_bank.cpp
  src/morphology.cpp
  src/body_matcher.cpp
  src/detector.cpp)
add_library(gppc::gppc ALIAS gppc)
target_include_directories(gppc PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(gppc PUBLIC Eigen3::Eigen PRIVATE fmt::fmt)
find_package(Threads REQUIRED)
target_link_libraries(gppc PRIVATE Threads::Threads)
gppc_warnings(gppc)
# The AVX2 kernels, chosen at run time where the CPU has AVX2 (the rest of the library, and
# the choice, stay baseline x86-64: no -march flag). Without FMA and contraction, so that
# every lane rounds as the baseline kernels do and both give the same results bit for bit.
option(GPPC_AVX2_KERNELS "Build the AVX2 kernels that x86-64 CPUs with AVX2 use" ON)
if(GPPC_AVX2_KERNELS AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$"
   AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_sources(gppc PRIVATE src/rasterize_avx2.cpp)
  set_source_files_properties(src/rasterize_avx2.cpp PROPERTIES
                              COMPILE_OPTIONS "-mavx2;-mno-fma;-ffp-contract=off")
  target_compile_definitions(gppc PRIVATE GPPC_AVX2_KERNELS=1)
endif()

# --- simulator and evaluation: scenes with ground truth, metrics -----------------------------
add_library(gppc_sim src/sim/mesh.cpp src/sim/render.cpp src/sim/generate.cpp src/eval/evaluate.cpp)
add_library(gppc::sim ALIAS gppc_sim)
target_link_libraries(gppc_sim PUBLIC gppc PRIVATE fmt::fmt)
gppc_warnings(gppc_sim)

if(GPPC_BUILD_CLI)
  # Debian's PCL config loads VTK, whose MPI module needs the MPI::MPI_C target.
  find_package(MPI COMPONENTS C QUIET)
  find_package(PCL 1.10 REQUIRED COMPONENTS common io)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
  find_package(CLI11 REQUIRED)
  find_package(yaml-cpp REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)

  # File formats, config files and pictures: the adapters between the world and the core.
  add_library(gppc_io STATIC apps/cloud_io.cpp apps/config_yaml.cpp apps/draw.cpp
                             apps/json_io.cpp)
  target_include_directories(gppc_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps)
  target_include_directories(gppc_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(gppc_io PUBLIC gppc gppc_sim nlohmann_json::nlohmann_json ${OpenCV_LIBS}
                                PRIVATE ${PCL_LIBRARIES} yaml-cpp fmt::fmt)
  gppc_warnings(gppc_io)
  include(GNUInstallDirs)
  # Where io::configFrom looks for the shipped template banks.
  target_compile_definitions(gppc_io PRIVATE GPPC_INSTALLED_DATA="${CMAKE_INSTALL_FULL_DATADIR}/gppc"
                                             GPPC_SOURCE_DATA="${PROJECT_SOURCE_DIR}/data")
  # PCL's headers shadow names.
  target_compile_options(gppc_io PRIVATE -Wno-shadow)

  add_executable(gppc_cli apps/main.cpp)
  set_target_properties(gppc_cli PROPERTIES OUTPUT_NAME gppc)
  target_link_libraries(gppc_cli PRIVATE gppc_io CLI11::CLI11 fmt::fmt)
  target_compile_definitions(gppc_cli PRIVATE GPPC_VERSION="${PROJECT_VERSION}")
  gppc_warnings(gppc_cli)
endif()

# --- ROS 1 node: Debian's ROS packages (libroscpp-dev, libsensor-msgs-dev, ...) -------------
if(GPPC_BUILD_ROS AND GPPC_BUILD_CLI)
  find_package(PkgConfig)
  if(PkgConfig_FOUND)
    pkg_check_modules(ROSCPP IMPORTED_TARGET roscpp)
  endif()
  find_path(GPPC_SENSOR_MSGS_DIR sensor_msgs/PointCloud2.h)
  find_path(GPPC_VISUALIZATION_MSGS_DIR visualization_msgs/MarkerArray.h)
  if(ROSCPP_FOUND AND GPPC_SENSOR_MSGS_DIR AND GPPC_VISUALIZATION_MSGS_DIR)
    # ROS 1's message headers do not compile as C++20: the ROS side is C++17 and reaches the
    # detector through detect_bridge.hpp, whose implementation is C++20 (ros/detect_bridge.hpp).
    add_library(gppc_ros_bridge STATIC ros/detect_bridge.cpp)
    target_include_directories(gppc_ros_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/ros)
    target_link_libraries(gppc_ros_bridge PUBLIC Eigen3::Eigen PRIVATE gppc gppc_io)
    gppc_warnings(gppc_ros_bridge)
    add_library(gppc_ros STATIC ros/ros_conversions.cpp)
    set_target_properties(gppc_ros PROPERTIES CXX_STANDARD 17)
    target_include_directories(gppc_ros SYSTEM PUBLIC ${GPPC_SENSOR_MSGS_DIR} ${GPPC_VISUALIZATION_MSGS_DIR})
    target_link_libraries(gppc_ros PUBLIC gppc_ros_bridge PkgConfig::ROSCPP PRIVATE fmt::fmt)
    gppc_warnings(gppc_ros)
    add_executable(gppc_node ros/gppc_node.cpp)
    set_target_properties(gppc_node PROPERTIES CXX_STANDARD 17)
    target_link_libraries(gppc_node PRIVATE gppc_ros)
    gppc_warnings(gppc_node)
    # The layout ROS 1 tools expect of a package: the node in lib/<package>, package.xml and
    # launch files in share/<package> (the shipped banks and presets are there too).
    install(TARGETS gppc_node RUNTIME DESTINATION lib/gppc)
    install(FILES package.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/gppc)
    install(FILES ros/launch/gppc.launch DESTINATION ${CMAKE_INSTALL_DATADIR}/gppc/launch)
    # roslaunch finds a node only under a prefix that holds catkin's marker file (Debian's
    # catkin adds /usr by itself); catkin writes the same empty file into its install spaces.
    if(NOT CMAKE_INSTALL_PREFIX STREQUAL "/usr")
      install(CODE "file(TOUCH \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/.catkin\")")
    endif()
  else()
    message(STATUS "gppc: roscpp, sensor_msgs or visualization_msgs not found: no ROS node")
  endif()
endif()

if(GPPC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(GPPC_BUILD_BENCH)
  set(GPPC_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "the shared data folder")
  add_subdirectory(bench)
endif()

# --- install and export: find_package(gppc) gives gppc::gppc --------------------------------
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS gppc EXPORT gppcTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/gppc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        PATTERN "sim" EXCLUDE PATTERN "eval" EXCLUDE)
install(EXPORT gppcTargets NAMESPACE gppc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gppc)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/gppcConfig.cmake.in
     "@PACKAGE_INIT@\ninclude(CMakeFindDependencyMacro)\nfind_dependency(Eigen3 3.3 NO_MODULE)\nfind_dependency(Threads)\nfind_dependency(fmt)\ninclude(\${CMAKE_CURRENT_LIST_DIR}/gppcTargets.cmake)\n")
configure_package_config_file(${CMAKE_CURRENT_BINARY_DIR}/gppcConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/gppcConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gppc)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/gppcConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gppcConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/gppcConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gppc)
if(GPPC_BUILD_CLI)
  install(TARGETS gppc_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES data/templates.txt data/templates_lidar.txt DESTINATION ${CMAKE_INSTALL_DATADIR}/gppc)
  install(FILES config/xtion.yaml config/lidar.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/gppc/config)
endif()
