# Python test of vtkAttributedObjectTableReader (wrapping, formats, errors, the AAL list).
avol_add_python_test(TestAttributedObjectTableReader)
