# Tests of vtkAttributedObjectTable (Mapper/): modification times of the setters, PrintSelf.
vtk_add_test_cxx(vtkAttributedVolumeCxxTests avol_tests NO_VALID TestAttributedObjectTable.cxx)
