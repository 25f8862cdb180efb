# The accuracy/time benchmark (Testing/Benchmarks/run-accuracy-benchmark runs it in full and
# plots it). ctest runs only its --smoke mode, which asserts accuracy bounds, never a time bound.
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel CommonSystem
  RenderingCore RenderingVolume RenderingOpenGL2 RenderingVolumeOpenGL2
  FiltersCore FiltersGeneral ImagingCore IOImage)

add_executable(attributedvolume-accuracy-benchmark AccuracyTimeBenchmark.cxx)
target_link_libraries(attributedvolume-accuracy-benchmark PRIVATE
  AttributedVolume::AttributedVolume avolcore
  VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::CommonSystem
  VTK::RenderingCore VTK::RenderingVolume VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2
  VTK::FiltersCore VTK::FiltersGeneral VTK::ImagingCore VTK::IOImage)
target_include_directories(attributedvolume-accuracy-benchmark PRIVATE
  "${PROJECT_SOURCE_DIR}/Testing/Common" "${PROJECT_SOURCE_DIR}/Filters"
  "${PROJECT_SOURCE_DIR}/Mapper/Core")
target_compile_options(attributedvolume-accuracy-benchmark PRIVATE -Wall -Wextra)
vtk_module_autoinit(TARGETS attributedvolume-accuracy-benchmark MODULES
  AttributedVolume::AttributedVolume VTK::RenderingCore VTK::RenderingOpenGL2
  VTK::RenderingVolume VTK::RenderingVolumeOpenGL2)

# Seconds: the R = 16 sphere at 128^2 with every setting and the VTK peers. The peers need an X
# display (Testing/run-tests provides one with xvfb-run); without one their rows say why.
add_test(NAME AttributedVolumeBenchmark-AccuracyTimeSmoke
  COMMAND attributedvolume-accuracy-benchmark --smoke
    --output "${CMAKE_BINARY_DIR}/Testing/Temporary/accuracy-benchmark-smoke")
set_tests_properties(AttributedVolumeBenchmark-AccuracyTimeSmoke PROPERTIES
  LABELS "benchmark" TIMEOUT 300)

# The cost of each effect (Testing/Benchmarks/EffectsCostBenchmark.cxx); ctest runs its smoke mode.
add_executable(attributedvolume-effects-benchmark EffectsCostBenchmark.cxx)
target_link_libraries(attributedvolume-effects-benchmark PRIVATE AttributedVolume::AttributedVolume
  VTK::CommonCore VTK::CommonDataModel VTK::CommonMath VTK::RenderingCore VTK::IOImage)
target_include_directories(attributedvolume-effects-benchmark PRIVATE
  "${PROJECT_SOURCE_DIR}/Testing/Common" "${PROJECT_SOURCE_DIR}/Filters")
target_compile_options(attributedvolume-effects-benchmark PRIVATE -Wall -Wextra)
vtk_module_autoinit(TARGETS attributedvolume-effects-benchmark MODULES
  AttributedVolume::AttributedVolume VTK::RenderingCore)
add_test(NAME AttributedVolumeBenchmark-EffectsSmoke COMMAND attributedvolume-effects-benchmark --smoke)
set_tests_properties(AttributedVolumeBenchmark-EffectsSmoke PROPERTIES LABELS "benchmark" TIMEOUT 120)

# Frame times against vtkFixedPointVolumeRayCastMapper (Testing/Benchmarks/PerformanceBenchmark.cxx).
add_executable(attributedvolume-performance-benchmark PerformanceBenchmark.cxx)
target_link_libraries(attributedvolume-performance-benchmark PRIVATE AttributedVolume::AttributedVolume
  VTK::CommonCore VTK::CommonDataModel VTK::CommonMath VTK::RenderingCore VTK::RenderingVolume
  VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2 VTK::IOImage)
target_include_directories(attributedvolume-performance-benchmark PRIVATE
  "${PROJECT_SOURCE_DIR}/Testing/Common" "${PROJECT_SOURCE_DIR}/Filters")
target_compile_options(attributedvolume-performance-benchmark PRIVATE -Wall -Wextra)
vtk_module_autoinit(TARGETS attributedvolume-performance-benchmark MODULES
  AttributedVolume::AttributedVolume VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingVolume
  VTK::RenderingVolumeOpenGL2)
add_test(NAME AttributedVolumeBenchmark-PerformanceSmoke
  COMMAND attributedvolume-performance-benchmark --smoke)
set_tests_properties(AttributedVolumeBenchmark-PerformanceSmoke PROPERTIES LABELS "benchmark" TIMEOUT 180)

# The core's rebuild after a change of the data (Testing/Benchmarks/RebuildBenchmark.cxx); no VTK.
add_executable(attributedvolume-rebuild-benchmark RebuildBenchmark.cxx)
target_link_libraries(attributedvolume-rebuild-benchmark PRIVATE avolcore)
target_include_directories(attributedvolume-rebuild-benchmark PRIVATE
  "${PROJECT_SOURCE_DIR}/Testing/Core" "${PROJECT_SOURCE_DIR}/Mapper/Core")
target_compile_options(attributedvolume-rebuild-benchmark PRIVATE -Wall -Wextra)
add_test(NAME AttributedVolumeBenchmark-RebuildSmoke COMMAND attributedvolume-rebuild-benchmark --smoke)
set_tests_properties(AttributedVolumeBenchmark-RebuildSmoke PROPERTIES LABELS "benchmark" TIMEOUT 60)

# Testing/Benchmarks/run-ab alternates two builds' --head-only runs; here one round of this build
# against itself, headless and in a window, so the script and the modes stay working (skipped
# without the head's data).
foreach (mode IN ITEMS headless window)
  add_test(NAME AttributedVolumeBenchmark-RunAbSmoke-${mode}
    COMMAND "${PROJECT_SOURCE_DIR}/Testing/Benchmarks/run-ab"
      "$<TARGET_FILE_DIR:attributedvolume-performance-benchmark>/.."
      "$<TARGET_FILE_DIR:attributedvolume-performance-benchmark>/.." 1 0 ${mode})
  set_tests_properties(AttributedVolumeBenchmark-RunAbSmoke-${mode} PROPERTIES
    LABELS "benchmark" TIMEOUT 120 SKIP_RETURN_CODE 77)
endforeach ()
