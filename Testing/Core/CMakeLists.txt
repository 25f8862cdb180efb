# Unit tests of the plain C++ core (avolcore): GoogleTest, no VTK.
find_package(GTest REQUIRED)
include(GoogleTest)

function (avol_core_test name)
  add_executable(${name} ${name}.cxx)
  target_link_libraries(${name} PRIVATE avolcore GTest::gtest GTest::gtest_main)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  gtest_discover_tests(${name} TEST_PREFIX "core." DISCOVERY_TIMEOUT 60)
endfunction ()

include("${CMAKE_CURRENT_SOURCE_DIR}/PhantomTests.cmake" OPTIONAL)
include("${CMAKE_CURRENT_SOURCE_DIR}/KernelTests.cmake" OPTIONAL)
include("${CMAKE_CURRENT_SOURCE_DIR}/StabilityTests.cmake" OPTIONAL)
