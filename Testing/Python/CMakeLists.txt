# Python tests run /usr/bin/python3 (Debian's VTK) on the package in the build tree.
function (avol_add_python_test name)
  add_test(NAME "AttributedVolumePython-${name}"
    COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/${name}.py")
  set_tests_properties("AttributedVolumePython-${name}" PROPERTIES
    ENVIRONMENT "PYTHONPATH=${AVOL_BUILD_PYTHONPATH};AVOL_TEST_OUTPUT=${CMAKE_BINARY_DIR}/Testing/Temporary"
    LABELS "python")
endfunction ()

if (AVOL_BUILD_PYTHONPATH)
  include("${CMAKE_CURRENT_SOURCE_DIR}/PhantomTests.cmake" OPTIONAL)
  include("${CMAKE_CURRENT_SOURCE_DIR}/MapperTests.cmake" OPTIONAL)
  include("${CMAKE_CURRENT_SOURCE_DIR}/ReaderTests.cmake" OPTIONAL)
endif ()
