find_package(GTest REQUIRED)
include(GoogleTest)
set(GPPC_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "the shared data folder")

function(gppc_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE gppc gppc_sim GTest::gtest_main fmt::fmt)
  target_compile_definitions(${name} PRIVATE GPPC_SHARED_DATA="${GPPC_SHARED_DATA}"
                                             GPPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

gppc_test(test_ground_plane)
target_include_directories(test_ground_plane PRIVATE ${PROJECT_SOURCE_DIR}/src)  # the refits' one-pass sums
gppc_test(test_projection)
gppc_test(test_grid_map)
target_include_directories(test_grid_map PRIVATE ${PROJECT_SOURCE_DIR}/src)  # the detector's rasterization
gppc_test(test_scan_surface)
gppc_test(test_body_matcher)
target_include_directories(test_body_matcher PRIVATE ${PROJECT_SOURCE_DIR}/src)  # the credit bound
gppc_test(test_morphology)
target_include_directories(test_morphology PRIVATE ${PROJECT_SOURCE_DIR}/src)  # an internal header
gppc_test(test_scan_angles)
target_include_directories(test_scan_angles PRIVATE ${PROJECT_SOURCE_DIR}/src)
gppc_test(test_ray_cells)
target_include_directories(test_ray_cells PRIVATE ${PROJECT_SOURCE_DIR}/src)
gppc_test(test_detector)
target_include_directories(test_detector PRIVATE ${PROJECT_SOURCE_DIR}/src)  # the ground stage as the detector runs it
# The AVX2 object links no symbol that baseline code could take (see the script).
add_test(NAME Avx2Kernels.DefineOnlyTheirOwnSymbols
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/avx2_symbols.sh $<TARGET_FILE:gppc>)
set_tests_properties(Avx2Kernels.DefineOnlyTheirOwnSymbols PROPERTIES SKIP_RETURN_CODE 77)
gppc_test(test_sim)
gppc_test(test_mesh)
gppc_test(test_eval)
if(GPPC_BUILD_CLI)
  gppc_test(test_io)
  target_link_libraries(test_io PRIVATE gppc_io)
  gppc_test(test_real_scenes)
  target_link_libraries(test_real_scenes PRIVATE gppc_io)
  gppc_test(test_cli)
  target_compile_definitions(test_cli PRIVATE GPPC_EXE="$<TARGET_FILE:gppc_cli>")
  add_dependencies(test_cli gppc_cli)
endif()
if(TARGET gppc_ros)
  # C++17 like the node (ROS message headers); the scene comes from a C++20 helper.
  add_library(gppc_ros_test_scene STATIC ros_test_scene.cpp)
  target_link_libraries(gppc_ros_test_scene PUBLIC gppc_ros_bridge PRIVATE gppc_sim)
  gppc_test(test_ros)
  set_target_properties(test_ros PROPERTIES CXX_STANDARD 17)
  target_link_libraries(test_ros PRIVATE gppc_ros gppc_ros_test_scene)
endif()
