# The demo of Examples/run-demo.
add_executable(attributedvolume-demo Cxx/AttributedVolumeDemo.cxx)
target_link_libraries(attributedvolume-demo PRIVATE AttributedVolume::AttributedVolume
  VTK::IOImage VTK::ImagingCore VTK::RenderingCore VTK::CommonCore VTK::CommonSystem)
target_include_directories(attributedvolume-demo PRIVATE "${PROJECT_SOURCE_DIR}/Testing/Common")
target_compile_options(attributedvolume-demo PRIVATE -Wall -Wextra)
vtk_module_autoinit(TARGETS attributedvolume-demo MODULES AttributedVolume::AttributedVolume
  VTK::RenderingCore)
install(TARGETS attributedvolume-demo RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")

if (BUILD_TESTING)
  # The demo's command line (no rendering): --help on stdout with exit code 0, bad values refused
  # with exit code 2 before anything is rendered or written.
  function (avol_demo_test name code regex)
    string(REPLACE ";" "^^" _args "${ARGN}")
    add_test(NAME "AttributedVolumeDemo-${name}"
      COMMAND ${CMAKE_COMMAND}
        "-DPROGRAM=$<TARGET_FILE:attributedvolume-demo>" "-DARGS=${_args}" "-DCODE=${code}"
        "-DREGEX=${regex}" "-DOUT_REGEX=${AVOL_DEMO_OUT_REGEX}"
        -P "${CMAKE_CURRENT_SOURCE_DIR}/RenderTestDriver.cmake")
    set_tests_properties("AttributedVolumeDemo-${name}" PROPERTIES LABELS "cli" TIMEOUT 60)
  endfunction ()
  set(AVOL_DEMO_OUT_REGEX "^usage: [^ ]*attributedvolume-demo \\[--output DIR\\] \\[--size PIXELS\\]")
  avol_demo_test(Help 0 "" --help)
  set(AVOL_DEMO_OUT_REGEX "")
  avol_demo_test(SizeNotANumber 2 "--size: \"abc\" is not an integer" --size abc)
  avol_demo_test(SizeTrailingText 2 "--size: \"64px\" is not an integer" --size 64px)
  avol_demo_test(SizeTooSmall 2 "--size: 8 is out of range \\[16, 16384\\]" --size 8)
  avol_demo_test(SizeTooLarge 2 "--size: 99999999999 is out of range" --size 99999999999)
  avol_demo_test(SizeMissing 2 "--size needs a value" --size)
  avol_demo_test(UnknownOption 2 "unknown option --bogus" --bogus)
endif ()
