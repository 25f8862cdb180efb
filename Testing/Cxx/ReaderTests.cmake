# Tests of vtkAttributedObjectTableReader (Filters/): Slicer, FreeSurfer, ITK-SNAP and mricron
# label tables, malformed lines, palettes, the real AAL list of mricron-data.
vtk_add_test_cxx(vtkAttributedVolumeCxxTests avol_tests NO_VALID TestAttributedObjectTableReader.cxx)
