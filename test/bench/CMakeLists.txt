# Benchmark drivers; test/bench/run_benchmarks.py runs them and writes CSV and plots.
add_executable(bench_core bench_core.cpp)
target_link_libraries(bench_core emulator_core)
add_executable(bench_tf bench_tf.cpp)
target_link_libraries(bench_tf emulator_ros)
add_executable(bench_workpieces bench_workpieces.cpp)
target_link_libraries(bench_workpieces emulator_core)
