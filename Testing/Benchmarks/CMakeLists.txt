# Benchmark programs: they print tables; ctest runs only small smoke versions of them.
include("${CMAKE_CURRENT_SOURCE_DIR}/Benchmarks.cmake" OPTIONAL)
