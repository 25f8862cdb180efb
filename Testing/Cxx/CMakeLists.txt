# C++ tests of the module, one executable (vtk_test_cxx_executable) with the rendering factory.
# Each area lists its tests in its own file; together they make avol_tests.
set(avol_tests)
include("${CMAKE_CURRENT_SOURCE_DIR}/PhantomTests.cmake" OPTIONAL)
include("${CMAKE_CURRENT_SOURCE_DIR}/DisplayTests.cmake" OPTIONAL)
include("${CMAKE_CURRENT_SOURCE_DIR}/MapperTests.cmake" OPTIONAL)

if (avol_tests)
  vtk_test_cxx_executable(vtkAttributedVolumeCxxTests avol_tests RENDERING_FACTORY)
  target_include_directories(vtkAttributedVolumeCxxTests PRIVATE
    "${CMAKE_CURRENT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}/Mapper" "${PROJECT_SOURCE_DIR}/Mapper/Core"
    "${PROJECT_SOURCE_DIR}/Filters" "${PROJECT_SOURCE_DIR}/Testing/Common")
  target_link_libraries(vtkAttributedVolumeCxxTests PRIVATE avolcore)
endif ()
