find_package(benchmark REQUIRED)
find_package(PCL 1.10 REQUIRED COMPONENTS common io filters sample_consensus segmentation)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
# The inputs both benchmarks run (simulated, real and LiDAR clouds, the scaled copies).
add_library(gppc_bench_inputs STATIC inputs.cpp)
target_link_libraries(gppc_bench_inputs PUBLIC gppc gppc_sim gppc_io)
target_compile_definitions(gppc_bench_inputs PRIVATE GPPC_SHARED_DATA="${GPPC_SHARED_DATA}"
                                                     GPPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(bench_pipeline bench_pipeline.cpp)
target_include_directories(bench_pipeline SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_include_directories(bench_pipeline PRIVATE ${PROJECT_SOURCE_DIR}/src)  # the detector's rasterization
target_link_libraries(bench_pipeline PRIVATE gppc_bench_inputs benchmark::benchmark
                                             ${PCL_LIBRARIES} ${OpenCV_LIBS} fmt::fmt)
# Least frames and instruction counts of one input (bench/alternate.sh, bench/instructions.sh).
add_executable(bench_frames frames.cpp)
target_link_libraries(bench_frames PRIVATE gppc_bench_inputs)
gppc_warnings(gppc_bench_inputs)
gppc_warnings(bench_frames)
