# The Python examples (Examples/Python/README.md) as tests: /usr/bin/python3 (Debian's VTK) on
# the package in the build tree, small images; each script checks what it shows and exits
# non-zero on failure. viewer and intermix_probe open a vtkRenderWindow (ctest runs under
# xvfb-run); head_figure returns 77 (skipped) without mricron-data. No __pycache__ in the
# source tree (the scripts import avol_scenes.py from their folder).
if (BUILD_TESTING AND AVOL_WRAP_PYTHON)
  set(_py_dir "${CMAKE_CURRENT_SOURCE_DIR}/Python")
  set(_py_out "${CMAKE_BINARY_DIR}/Testing/Temporary/python-examples")
  function (avol_python_example name)
    add_test(NAME "AttributedVolumePython-${name}"
      COMMAND /usr/bin/python3 "${_py_dir}/${name}.py" --output "${_py_out}" ${ARGN})
    set_tests_properties("AttributedVolumePython-${name}" PROPERTIES
      ENVIRONMENT "PYTHONPATH=${AVOL_BUILD_PYTHONPATH};LD_LIBRARY_PATH=${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR};PYTHONDONTWRITEBYTECODE=1"
      LABELS "python;examples" TIMEOUT 120)
  endfunction ()

  avol_python_example(head_figure --size 128 --skip-code 77)
  set_tests_properties(AttributedVolumePython-head_figure PROPERTIES SKIP_RETURN_CODE 77)
  avol_python_example(helix_figure --size 128)
  avol_python_example(viewer --test --size 400)
  avol_python_example(intermix_probe --size 256)
  avol_python_example(endoscopic_flight --size 96 --frames 4)
  avol_python_example(multimodality --size 128)
  avol_python_example(colour_volume --size 128)
endif ()
