# Tests of vtkAttributedVolumeMapper.
vtk_add_test_cxx(vtkAttributedVolumeCxxTests avol_tests NO_VALID
  TestAttributedVolumeMapperAccuracy.cxx)
