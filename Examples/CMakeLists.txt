# Examples and the command-line renderer.
include("${CMAKE_CURRENT_SOURCE_DIR}/Examples.cmake" OPTIONAL)
include("${CMAKE_CURRENT_SOURCE_DIR}/Render.cmake")
include("${CMAKE_CURRENT_SOURCE_DIR}/Python/Python.cmake" OPTIONAL)
