# avolcore: the ray caster of AttributedVolume in plain C++17 + GLM. No VTK type appears here;
# Testing/Core unit-tests it without VTK.
set(sources avolMacroCells.cxx avolRayCaster.cxx avolPhantom.cxx
  avolKernelsUInt8.cxx avolKernelsInt16.cxx avolKernelsUInt16.cxx avolKernelsFloat32.cxx)
add_library(avolcore STATIC ${sources} avolCore.h avolSortedUnion.h)
# Hidden symbols: linked into the module's shared library, the kernels' calls to their helpers
# are direct (not through the PLT, as interposable default-visibility symbols would be). A
# program that links avolcore and the module holds two copies of the core, which is harmless as
# long as the core keeps no mutable global state.
set_target_properties(avolcore PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(avolcore PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>")
target_link_libraries(avolcore PUBLIC glm::glm)
find_package(Threads REQUIRED)
target_link_libraries(avolcore PUBLIC Threads::Threads)
target_compile_options(avolcore PRIVATE -Wall -Wextra)
