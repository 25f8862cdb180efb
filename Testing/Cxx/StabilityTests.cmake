# Stability of vtkAttributedVolumeMapper on the headless path (RenderToImage): vtkImageData
# geometry (extent, origin, spacing extremes, direction matrix with a vtkVolume user matrix),
# every scalar type, label extremes, bad input, determinism across thread counts.
vtk_add_test_cxx(vtkAttributedVolumeCxxTests avol_tests NO_VALID
  TestAttributedVolumeMapperStability.cxx)
