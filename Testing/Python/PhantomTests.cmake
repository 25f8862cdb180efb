# Python test of vtkAnalyticPhantomSource (wrapping, arrays, ground truth, errors).
avol_add_python_test(TestAnalyticPhantomSource)
