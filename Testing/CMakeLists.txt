# Tests of the VTK module (added by vtk_module_build). Core unit tests: Testing/Core.
add_subdirectory(Cxx)
add_subdirectory(Python)
