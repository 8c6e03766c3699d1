find_package(benchmark REQUIRED)
find_package(PCL 1.10 REQUIRED COMPONENTS common io filters sample_consensus segmentation)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
add_executable(bench_pipeline bench_pipeline.cpp)
target_include_directories(bench_pipeline SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_include_directories(bench_pipeline PRIVATE ${PROJECT_SOURCE_DIR}/src)  # the detector's rasterization
target_link_libraries(bench_pipeline PRIVATE gppc gppc_sim gppc_io benchmark::benchmark
                                             ${PCL_LIBRARIES} ${OpenCV_LIBS} fmt::fmt)
target_compile_definitions(bench_pipeline PRIVATE GPPC_SHARED_DATA="${GPPC_SHARED_DATA}"
                                                   GPPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
