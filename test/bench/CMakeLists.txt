# Benchmark drivers (run by test/bench/run_benchmarks.py, which writes CSV and plots).
add_executable(bench_core bench_core.cpp)
target_link_libraries(bench_core emulator_core)
