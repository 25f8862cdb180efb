# C++ tests of the module, one executable (vtk_test_cxx_executable) with the rendering factory.
# Each area lists its tests in its own file; together they make avol_tests.
set(avol_tests)
include("${CMAKE_CURRENT_SOURCE_DIR}/PhantomTests.cmake" OPTIONAL)
include("${CMAKE_CURRENT_SOURCE_DIR}/DisplayTests.cmake" OPTIONAL)
include("${CMAKE_CURRENT_SOURCE_DIR}/MapperTests.cmake" OPTIONAL)
include("${CMAKE_CURRENT_SOURCE_DIR}/ReaderTests.cmake" OPTIONAL)
include("${CMAKE_CURRENT_SOURCE_DIR}/TableTests.cmake" OPTIONAL)
include("${CMAKE_CURRENT_SOURCE_DIR}/StabilityTests.cmake" OPTIONAL)

if (avol_tests)
  # Mesa's llvmpipe raises floating-point exceptions while creating a context: keep them off
  # (VTK's test driver turns them on in Debug and sanitizer builds).
  vtk_test_cxx_executable(vtkAttributedVolumeCxxTests avol_tests RENDERING_FACTORY
    DISABLE_FLOATING_POINT_EXCEPTIONS)
  target_include_directories(vtkAttributedVolumeCxxTests PRIVATE
    "${CMAKE_CURRENT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}/Mapper" "${PROJECT_SOURCE_DIR}/Mapper/Core"
    "${PROJECT_SOURCE_DIR}/Filters" "${PROJECT_SOURCE_DIR}/Testing/Common")
  find_package(OpenGL REQUIRED)
  target_link_libraries(vtkAttributedVolumeCxxTests PRIVATE avolcore OpenGL::GL)
endif ()

# The stability test again on VTK's other SMP backends, chosen at run time (skipped for one VTK
# was built without): bit-identical images, and the progress and abort of the rebuild after a
# change of the data, whose calling thread only waits on STDThread.
if (TARGET vtkAttributedVolumeCxxTests)
  foreach (backend IN ITEMS STDThread Sequential)
    set(name "AttributedVolume::AttributedVolumeCxx-TestAttributedVolumeMapperStability-${backend}")
    add_test(NAME "${name}"
      COMMAND vtkAttributedVolumeCxxTests TestAttributedVolumeMapperStability
        -D "${CMAKE_BINARY_DIR}/Testing/Data" -T "${CMAKE_BINARY_DIR}/Testing/Temporary"
      WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
    set_tests_properties("${name}" PROPERTIES
      ENVIRONMENT "VTK_SMP_BACKEND_IN_USE=${backend}" SKIP_RETURN_CODE 125
      FAIL_REGULAR_EXPRESSION "(\n|^)ERROR: ;ERR\\|;instance(s)? still around"
      LABELS "AttributedVolume::AttributedVolume;vtkAttributedVolume")
  endforeach ()
endif ()
