# attributedvolume-render: the command-line renderer (Examples/Cxx/AttributedVolumeRender.cxx).
add_executable(attributedvolume-render Cxx/AttributedVolumeRender.cxx)
target_link_libraries(attributedvolume-render PRIVATE AttributedVolume::AttributedVolume
  VTK::IOImage VTK::IOXML VTK::RenderingCore VTK::CommonCore VTK::CommonDataModel
  VTK::CommonMath VTK::CommonSystem)
target_compile_options(attributedvolume-render PRIVATE -Wall -Wextra)
vtk_module_autoinit(TARGETS attributedvolume-render MODULES AttributedVolume::AttributedVolume
  VTK::RenderingCore)
install(TARGETS attributedvolume-render RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")

if (BUILD_TESTING)
  # Test inputs (the phantom in every format, label tables, bad files) and output checks.
  add_executable(avol-render-testdata Cxx/AttributedVolumeRenderTestData.cxx)
  target_link_libraries(avol-render-testdata PRIVATE AttributedVolume::AttributedVolume
    VTK::IOImage VTK::IOXML VTK::CommonCore VTK::CommonDataModel VTK::CommonMath)
  target_compile_options(avol-render-testdata PRIVATE -Wall -Wextra)

  set(_cli_dir "${CMAKE_BINARY_DIR}/Testing/Temporary/render-cli")
  add_test(NAME AttributedVolumeCLI-Data
    COMMAND ${CMAKE_COMMAND} -E make_directory "${_cli_dir}")
  add_test(NAME AttributedVolumeCLI-WriteData
    COMMAND avol-render-testdata write "${_cli_dir}")
  set_tests_properties(AttributedVolumeCLI-Data PROPERTIES FIXTURES_SETUP avol_cli_dir)
  set_tests_properties(AttributedVolumeCLI-WriteData PROPERTIES
    FIXTURES_SETUP avol_cli_data FIXTURES_REQUIRED avol_cli_dir)

  # avol_cli_test(NAME <name> [CODE <exit code, default 0>] [REGEX <stdout+stderr must match>]
  #               ARGS <arguments of attributedvolume-render> [CHECK <avol-render-testdata args>])
  # Runs the renderer through Examples/RenderTestDriver.cmake, which checks the exit code, the
  # output and then runs the check.
  function (avol_cli_test)
    cmake_parse_arguments(PARSE_ARGV 0 t "" "NAME;CODE;REGEX" "ARGS;CHECK")
    if (NOT DEFINED t_CODE)
      set(t_CODE 0)
    endif ()
    string(REPLACE ";" "^^" _args "${t_ARGS}")
    string(REPLACE ";" "^^" _check "${t_CHECK}")
    add_test(NAME "AttributedVolumeCLI-${t_NAME}"
      COMMAND ${CMAKE_COMMAND}
        "-DPROGRAM=$<TARGET_FILE:attributedvolume-render>"
        "-DCHECKER=$<TARGET_FILE:avol-render-testdata>"
        "-DARGS=${_args}" "-DCODE=${t_CODE}" "-DREGEX=${t_REGEX}" "-DCHECK=${_check}"
        -P "${CMAKE_CURRENT_SOURCE_DIR}/RenderTestDriver.cmake")
    set_tests_properties("AttributedVolumeCLI-${t_NAME}" PROPERTIES
      FIXTURES_REQUIRED avol_cli_data LABELS "cli" TIMEOUT 300)
  endfunction ()

  set(d "${_cli_dir}")
  avol_cli_test(NAME Help REGEX "Usage:.*--gray FILE.*Exit codes" ARGS --help)
  # Renders: the size is the PNG's; --compare doubles the width.
  avol_cli_test(NAME PNG REGEX "wrote .*phantom.png \\(128 x 96\\)"
    ARGS --gray ${d}/phantom.vti --size 128x96 --view anterior --azimuth 30 --elevation 20
      --output ${d}/phantom.png
    CHECK check-png ${d}/phantom.png 128 96)
  avol_cli_test(NAME Compare REGEX "classical \\| reclassified"
    ARGS --gray ${d}/gray.vti --labels ${d}/labels.vti --table ${d}/shells.ctbl
      --range 1:40:119.99 --range 2:120:199.99 --range 3:200:255 --size 128x96 --compare
      --view left --zoom 2 --output ${d}/compare.png
    CHECK check-png ${d}/compare.png 256 96)
  # Every input format; NIfTI sform (translation 100, 200, 300) in the hit positions.
  avol_cli_test(NAME NIfTI
    ARGS --gray ${d}/gray.nii.gz --labels ${d}/labels.nii.gz --default-range 40:255 --size 96x96
      --view superior --output-data ${d}/nifti.vti --quiet
    CHECK check-vti ${d}/nifti.vti 96 96 100 163 200 263 300 363)
  avol_cli_test(NAME NrrdMetaImage
    ARGS --gray ${d}/gray.mha --labels ${d}/labels.nrrd --size 96x64 --view posterior
      --mode dda --output ${d}/nrrd.png --output-data ${d}/nrrd.vti
    CHECK check-vti ${d}/nrrd.vti 96 64 0 63 0 63 0 63)
  # Every quality option; an explicit camera with parallel projection.
  avol_cli_test(NAME Quality REGEX "reclassify .* ms +kernel"
    ARGS --gray ${d}/phantom.vti --size 96x96 --interpolation bspline --locator illinois
      --tolerance 1e-4 --max-steps 40 --gradient central --sample-distance 0.25 --threads 2
      --camera-position 140,-90,100 --focal-point 32,32,32 --view-up 0,0,1 --parallel-scale 40
      --hide 1 --verbose --output ${d}/quality.png
    CHECK check-png ${d}/quality.png 96 96)
  avol_cli_test(NAME Progress REGEX "reclassify +\\[#+\\] 100%"
    ARGS --gray ${d}/phantom.vti --size 64x64 --progress --mode reclassify --output ${d}/progress.png)
  avol_cli_test(NAME ListObjects REGEX "middle_shell.*4 objects, 3 drawn"
    ARGS --gray ${d}/phantom.vti --table ${d}/shells.ctbl --list-objects)
  # The image does not depend on the number of threads.
  avol_cli_test(NAME Threads1 ARGS --gray ${d}/phantom.vti --size 80x80 --threads 1 --quiet
    --output ${d}/threads1.png)
  avol_cli_test(NAME Threads2 ARGS --gray ${d}/phantom.vti --size 80x80 --threads 2 --quiet
    --output ${d}/threads2.png CHECK same-png ${d}/threads1.png ${d}/threads2.png)
  set_tests_properties(AttributedVolumeCLI-Threads2 PROPERTIES DEPENDS AttributedVolumeCLI-Threads1)

  # Errors: each kind with its exit code and message.
  set(out --output ${d}/never.png)
  avol_cli_test(NAME ErrorMissingFile CODE 3 REGEX "gray volume \"[^\"]*nothere.nii\" does not exist"
    ARGS --gray ${d}/nothere.nii ${out})
  avol_cli_test(NAME ErrorMissingTable CODE 3 REGEX "label table .* does not exist"
    ARGS --gray ${d}/phantom.vti --table ${d}/nothere.ctbl ${out})
  avol_cli_test(NAME ErrorUnknownFormat CODE 4 REGEX "unknown format"
    ARGS --gray ${d}/volume.xyz ${out})
  avol_cli_test(NAME ErrorUnreadable CODE 4 REGEX "not a readable NIfTI file"
    ARGS --gray ${d}/garbage.nii ${out})
  avol_cli_test(NAME ErrorMalformedTable CODE 4 REGEX "bad.ctbl:3: expected 'label name R G B A'"
    ARGS --gray ${d}/phantom.vti --table ${d}/bad.ctbl ${out})
  avol_cli_test(NAME ErrorGridDimensions CODE 5 REGEX "32 x 32 x 32 voxels\\) differs .*64 x 64 x 64"
    ARGS --gray ${d}/gray.vti --labels ${d}/labels-dims.vti ${out})
  avol_cli_test(NAME ErrorGridSpacing CODE 5 REGEX "not on the gray volume's grid \\(spacing 1.5"
    ARGS --gray ${d}/gray.vti --labels ${d}/labels-spacing.vti ${out})
  avol_cli_test(NAME ForceGrid REGEX "warning: label map and gray volume grids differ"
    ARGS --gray ${d}/gray.vti --labels ${d}/labels-spacing.vti --force-grid --size 32x32 ${out})
  avol_cli_test(NAME ErrorUnknownHide CODE 6 REGEX "--hide 7: the label is not in the label map \\(labels of the map: 0, 1, 2, 3\\)"
    ARGS --gray ${d}/phantom.vti --hide 7 ${out})
  avol_cli_test(NAME ErrorUnknownRange CODE 6 REGEX "--range 9: the label is neither in the table nor"
    ARGS --gray ${d}/phantom.vti --table ${d}/shells.ctbl --range 9:0:10 ${out})
  avol_cli_test(NAME ErrorBadMode CODE 2 REGEX "--mode: \"fast\" is not one of reclassify\\|dda\\|nearest"
    ARGS --gray ${d}/phantom.vti --mode fast ${out})
  avol_cli_test(NAME ErrorBadSize CODE 2 REGEX "--size: 0 is out of range"
    ARGS --gray ${d}/phantom.vti --size 0x64 ${out})
  avol_cli_test(NAME ErrorBadRange CODE 2 REGEX "--range: the lower bound of \"1:50:10\" is above"
    ARGS --gray ${d}/phantom.vti --range 1:50:10 ${out})
  avol_cli_test(NAME ErrorUnknownOption CODE 2 REGEX "unknown option \"--colour\""
    ARGS --gray ${d}/phantom.vti --colour red ${out})
  avol_cli_test(NAME ErrorNoOutput CODE 2 REGEX "nothing to write"
    ARGS --gray ${d}/phantom.vti)
  avol_cli_test(NAME ErrorOutputFolder CODE 7 REGEX "the folder .* does not exist"
    ARGS --gray ${d}/phantom.vti --output ${d}/no/such/folder.png)
  avol_cli_test(NAME ErrorOutputName CODE 2 REGEX "--output .*o.tif: the image is written as PNG"
    ARGS --gray ${d}/phantom.vti --output ${d}/o.tif)
  avol_cli_test(NAME ErrorOutputDataName CODE 2 REGEX "--output-data .*o.vtk: the arrays are written as VTK XML"
    ARGS --gray ${d}/phantom.vti --output-data ${d}/o.vtk)

  # The Colin27 head with the AAL atlas (mricron-data), if installed.
  set(_t "/usr/share/mricron/templates")
  if (EXISTS "${_t}/ch2.nii.gz" AND EXISTS "${_t}/aal.nii.gz" AND EXISTS "${_t}/aal.nii.txt")
    avol_cli_test(NAME Head REGEX "wrote .*head.png \\(128 x 128\\)"
      ARGS --gray ${_t}/ch2.nii.gz --labels ${_t}/aal.nii.gz --table ${_t}/aal.nii.txt
        --range 0:35:255 --default-range 55:255 --view left --size 128x128 --output ${d}/head.png
      CHECK check-png ${d}/head.png 128 128)
  endif ()
endif ()
