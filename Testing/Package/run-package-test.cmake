# The CMake package test: configures, builds and runs Testing/Package against AttributedVolume
# from the build tree (MODE=build) or from a fresh installation of it (MODE=install).
#   cmake -DMODE=build|install -DBUILD_DIR=<build> -DWORK_DIR=<scratch> -P run-package-test.cmake
foreach (var MODE BUILD_DIR WORK_DIR)
  if (NOT DEFINED ${var})
    message(FATAL_ERROR "run-package-test: ${var} is not set")
  endif ()
endforeach ()
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

function (run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if (NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}")
  endif ()
  message(STATUS "${what}: ok")
  set(last_output "${out}" PARENT_SCOPE)
endfunction ()

if (MODE STREQUAL "build")
  set(package "-DAttributedVolume_DIR=${BUILD_DIR}")
elseif (MODE STREQUAL "install")
  run("installing into ${WORK_DIR}/prefix" "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix")
  set(package "-DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix")
else ()
  message(FATAL_ERROR "run-package-test: MODE is build or install, not '${MODE}'")
endif ()
run("configuring the consumer" "${CMAKE_COMMAND}" -S "${CMAKE_CURRENT_LIST_DIR}" -B "${WORK_DIR}/consumer"
  -DCMAKE_BUILD_TYPE=Release ${package})
run("building it" "${CMAKE_COMMAND}" --build "${WORK_DIR}/consumer")
run("running it" "${WORK_DIR}/consumer/consumer")
message(STATUS "${last_output}")
