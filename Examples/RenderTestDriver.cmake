# Runs attributedvolume-render for a test of Examples/Render.cmake:
#   cmake -DPROGRAM=... -DCHECKER=... -DARGS=a^^b -DCODE=0 -DREGEX=... -DCHECK=c^^d -P this
# Fails unless the exit code is CODE, stdout+stderr match REGEX (if given), stdout alone matches
# OUT_REGEX (if given) and the CHECKER run with CHECK (if given) succeeds.
string(REPLACE "^^" ";" _args "${ARGS}")
execute_process(COMMAND "${PROGRAM}" ${_args}
  RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
message("${_out}${_err}")
if (NOT "${_rc}" STREQUAL "${CODE}")
  message(FATAL_ERROR "exit code ${_rc}, expected ${CODE}")
endif ()
if (NOT "${REGEX}" STREQUAL "" AND NOT "${_out}${_err}" MATCHES "${REGEX}")
  message(FATAL_ERROR "the output does not match: ${REGEX}")
endif ()
if (NOT "${OUT_REGEX}" STREQUAL "" AND NOT "${_out}" MATCHES "${OUT_REGEX}")
  message(FATAL_ERROR "the standard output does not match: ${OUT_REGEX}")
endif ()
if (NOT "${CHECK}" STREQUAL "")
  string(REPLACE "^^" ";" _check "${CHECK}")
  execute_process(COMMAND "${CHECKER}" ${_check} RESULT_VARIABLE _crc OUTPUT_VARIABLE _cout
    ERROR_VARIABLE _cerr)
  message("${_cout}${_cerr}")
  if (NOT "${_crc}" STREQUAL "0")
    message(FATAL_ERROR "check failed: ${CHECKER} ${_check}")
  endif ()
endif ()
