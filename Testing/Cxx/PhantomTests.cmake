# Tests of vtkAnalyticPhantomSource (Filters/): pipeline output, streaming, errors, ground truth.
vtk_add_test_cxx(vtkAttributedVolumeCxxTests avol_tests NO_VALID TestAnalyticPhantomSource.cxx)
