cmake_minimum_required(VERSION 3.16)
# C is needed because Debian's VTK::mpi interface is found through FindMPI(C).
project(AttributedVolume VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if (NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif ()

option(BUILD_SHARED_LIBS "Build shared libraries (VTK modules must be shared here)" ON)
option(AVOL_BUILD_TESTING "Build the tests" ON)
option(AVOL_BUILD_BENCHMARKS "Build the benchmark programs" ON)
option(AVOL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

include(GNUInstallDirs)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")
set(CMAKE_INSTALL_RPATH "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}")

if (AVOL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif ()

# Every module a test or example uses must be listed here (TEST_DEPENDS of vtk.module too).
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel CommonMath CommonSystem CommonTransforms
  RenderingCore RenderingVolume RenderingOpenGL2 RenderingVolumeOpenGL2 glew
  InteractionStyle FiltersCore FiltersSources FiltersGeneral ImagingCore IOImage IOXML
  TestingCore TestingRendering
  OPTIONAL_COMPONENTS Python WrappingPythonCore)
find_package(glm REQUIRED)

if (AVOL_BUILD_TESTING)
  include(CTest)
  enable_testing()
endif ()

# Python: `import attributedvolume` next to Debian's vtkmodules (the tests need the paths
# before vtk_module_build adds Testing/).
find_package(Python3 COMPONENTS Interpreter)
set(AVOL_WRAP_PYTHON OFF)
if (Python3_FOUND AND TARGET VTK::WrappingPythonCore)
  set(AVOL_WRAP_PYTHON ON)
  set(AVOL_PYTHON_SITE
    "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages")
  set(AVOL_BUILD_PYTHONPATH "${CMAKE_BINARY_DIR}/${AVOL_PYTHON_SITE}")
endif ()

# The ray caster: plain C++17 + GLM, no VTK types. Built and unit-tested on its own.
add_subdirectory(Mapper/Core)

# The VTK module lives in Mapper/ (Mapper/vtk.module is a link to the top-level vtk.module,
# because vtk_module_build adds the module's folder as a subdirectory of its own).
vtk_module_scan(
  MODULE_FILES        "${CMAKE_CURRENT_SOURCE_DIR}/Mapper/vtk.module"
  REQUEST_MODULES     AttributedVolume::AttributedVolume
  PROVIDES_MODULES    avol_modules
  ENABLE_TESTS        "${AVOL_BUILD_TESTING}")

vtk_module_build(
  MODULES             ${avol_modules}
  INSTALL_EXPORT      AttributedVolume
  ARCHIVE_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  HEADERS_DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/attributedvolume"
  CMAKE_DESTINATION   "${CMAKE_INSTALL_LIBDIR}/cmake/AttributedVolume"
  LICENSE_DESTINATION "${CMAKE_INSTALL_DATAROOTDIR}/licenses/AttributedVolume"
  TEST_DIRECTORY_NAME "../Testing"
  TEST_INPUT_DATA_DIRECTORY  "${CMAKE_CURRENT_SOURCE_DIR}/Testing/Data"
  TEST_OUTPUT_DATA_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/Testing/Data"
  TEST_OUTPUT_DIRECTORY      "${CMAKE_CURRENT_BINARY_DIR}/Testing/Temporary"
  VERSION             "${PROJECT_VERSION}"
  SOVERSION           "${PROJECT_VERSION_MAJOR}")

if (AVOL_WRAP_PYTHON)
  vtk_module_wrap_python(
    MODULES             ${avol_modules}
    TARGET              AttributedVolume::Python
    PYTHON_PACKAGE      attributedvolume
    MODULE_DESTINATION  "${AVOL_PYTHON_SITE}"
    LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
    CMAKE_DESTINATION   "${CMAKE_INSTALL_LIBDIR}/cmake/AttributedVolume"
    INSTALL_EXPORT      AttributedVolumePython
    BUILD_STATIC        OFF
    INSTALL_HEADERS     OFF)
  configure_file(Mapper/Python/__init__.py
    "${CMAKE_BINARY_DIR}/${AVOL_PYTHON_SITE}/attributedvolume/__init__.py" COPYONLY)
  install(FILES Mapper/Python/__init__.py DESTINATION "${AVOL_PYTHON_SITE}/attributedvolume")
  install(EXPORT AttributedVolumePython NAMESPACE AttributedVolume::
    DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/AttributedVolume")
  # `source build/avol-env.sh` makes /usr/bin/python3 find the package in the build tree.
  file(WRITE "${CMAKE_BINARY_DIR}/avol-env.sh"
    "export PYTHONPATH=\"${AVOL_BUILD_PYTHONPATH}\${PYTHONPATH:+:\$PYTHONPATH}\"\n"
    "export LD_LIBRARY_PATH=\"${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}\${LD_LIBRARY_PATH:+:\$LD_LIBRARY_PATH}\"\n")
endif ()

# The CMake package: find_package(AttributedVolume) in another project.
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/AttributedVolumeConfig.cmake.in
  "${CMAKE_BINARY_DIR}/AttributedVolumeConfig.cmake"
  INSTALL_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/AttributedVolume")
write_basic_package_version_file("${CMAKE_BINARY_DIR}/AttributedVolumeConfigVersion.cmake"
  COMPATIBILITY SameMajorVersion)
install(FILES
  "${CMAKE_BINARY_DIR}/AttributedVolumeConfig.cmake"
  "${CMAKE_BINARY_DIR}/AttributedVolumeConfigVersion.cmake"
  DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/AttributedVolume")
# The same package from the build tree (AttributedVolume_DIR=<build>): its targets, exported
# there as they are installed.
export(EXPORT AttributedVolume NAMESPACE AttributedVolume::
  FILE "${CMAKE_BINARY_DIR}/AttributedVolume-targets.cmake")

add_subdirectory(Examples)
if (AVOL_BUILD_TESTING)
  add_subdirectory(Testing/Core)
  # The CMake package as another project uses it: from the build tree and installed.
  foreach (mode IN ITEMS build install)
    add_test(NAME "package.${mode}"
      COMMAND "${CMAKE_COMMAND}" -DMODE=${mode} "-DBUILD_DIR=${CMAKE_BINARY_DIR}"
        "-DWORK_DIR=${CMAKE_BINARY_DIR}/Testing/Temporary/package-${mode}"
        -P "${CMAKE_CURRENT_SOURCE_DIR}/Testing/Package/run-package-test.cmake")
    set_tests_properties("package.${mode}" PROPERTIES LABELS "package" TIMEOUT 600)
  endforeach ()
  if (AVOL_BUILD_BENCHMARKS)
    add_subdirectory(Testing/Benchmarks)
  endif ()
endif ()
