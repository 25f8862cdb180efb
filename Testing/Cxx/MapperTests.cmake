# Tests of vtkAttributedVolumeMapper.
vtk_add_test_cxx(vtkAttributedVolumeCxxTests avol_tests NO_VALID
  TestAttributedVolumeMapperAccuracy.cxx
  TestAttributedVolumeMapperPick.cxx
  TestAttributedVolumeMapperMultiModality.cxx
  TestAttributedVolumeMapperThinObjects.cxx
  TestAttributedVolumeMapperColorClasses.cxx
  TestAttributedVolumeMapperManualObjects.cxx)
# Regression images (baselines in Testing/Data/Baseline), rendered through a render window.
vtk_add_test_cxx(vtkAttributedVolumeCxxTests avol_tests
  TestAttributedVolumeMapperViews.cxx
  TestAttributedVolumeMapperIntermixed.cxx
  TestAttributedVolumeMapperEndoscopic.cxx
  TestAttributedVolumeMapperEffects.cxx)
