# The VTK module AttributedVolume::AttributedVolume: the VTK-facing classes of Mapper/ and
# Filters/. The ray caster itself is the plain C++ target avolcore (Mapper/Core).
set(classes
  vtkAttributedObjectTable
  vtkAttributedVolumeMapper
  ../Filters/vtkAnalyticPhantomSource
  ../Filters/vtkAttributedObjectTableReader)

set(private_classes
  vtkAttributedVolumeDisplay)

vtk_module_add_module(AttributedVolume::AttributedVolume
  CLASSES ${classes}
  PRIVATE_CLASSES ${private_classes})

# Filters/ holds public classes of the module too (the installed headers share one folder).
vtk_module_include(AttributedVolume::AttributedVolume
  PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/../Filters>"
  PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/Core")
# BUILD_INTERFACE: the static core is linked into the shared module and is not installed.
vtk_module_link(AttributedVolume::AttributedVolume PRIVATE $<BUILD_INTERFACE:avolcore>)
vtk_module_compile_options(AttributedVolume::AttributedVolume PRIVATE -Wall -Wextra)
