# The demo of Examples/run-demo.
add_executable(attributedvolume-demo Cxx/AttributedVolumeDemo.cxx)
target_link_libraries(attributedvolume-demo PRIVATE AttributedVolume::AttributedVolume
  VTK::IOImage VTK::ImagingCore VTK::RenderingCore VTK::CommonCore VTK::CommonSystem)
target_include_directories(attributedvolume-demo PRIVATE "${PROJECT_SOURCE_DIR}/Testing/Common")
target_compile_options(attributedvolume-demo PRIVATE -Wall -Wextra)
vtk_module_autoinit(TARGETS attributedvolume-demo MODULES AttributedVolume::AttributedVolume
  VTK::RenderingCore)
install(TARGETS attributedvolume-demo RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
