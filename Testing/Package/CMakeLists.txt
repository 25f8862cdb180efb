# A project that uses AttributedVolume as a CMake package, exactly as the README says: built by
# the package test (run-package-test.cmake) against the build tree or an installed copy.
cmake_minimum_required(VERSION 3.16)
project(AttributedVolumeConsumer C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel RenderingCore)
find_package(AttributedVolume REQUIRED)
add_executable(consumer consumer.cxx)
target_link_libraries(consumer PRIVATE AttributedVolume::AttributedVolume ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS consumer MODULES AttributedVolume::AttributedVolume ${VTK_LIBRARIES})
