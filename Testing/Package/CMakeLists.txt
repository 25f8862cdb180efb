# A project that uses AttributedVolume as a CMake package with the README's CMake lines (its
# consumer.cxx renders headless, with RenderToImage, where the README's snippet opens a window):
# built by the package test (run-package-test.cmake) against the build tree or an installed copy.
cmake_minimum_required(VERSION 3.16)
project(AttributedVolumeConsumer C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel RenderingCore)
find_package(AttributedVolume REQUIRED)
add_executable(consumer consumer.cxx)
target_link_libraries(consumer PRIVATE AttributedVolume::AttributedVolume ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS consumer MODULES ${VTK_LIBRARIES}) # VTK's own object factories
