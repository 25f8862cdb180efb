# Tests of the private compositing helper vtkAttributedVolumeDisplay (Mapper/). The test checks
# colour and depth numerically against a reference render, so it needs no baseline image.
# It includes the private header by relative path (private headers are not on any include path).
# It also compares raw OpenGL state with vtkOpenGLState's cache, so the test executable links
# the GL library (see CMakeLists.txt).
vtk_add_test_cxx(vtkAttributedVolumeCxxTests avol_tests NO_VALID
  TestAttributedVolumeDisplay.cxx)
