# Run at build time: writes build_info.cpp with the current git revision, touching the file only
# when its content changes (so an unchanged tree does not relink).
execute_process(COMMAND git -C "${SOURCE_DIR}" describe --always --dirty --abbrev=12
                OUTPUT_VARIABLE PARAROM_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET RESULT_VARIABLE git_result)
if(NOT git_result EQUAL 0 OR PARAROM_GIT_REVISION STREQUAL "")
  set(PARAROM_GIT_REVISION "unknown")
endif()
set(PROJECT_VERSION "${PROJECT_VERSION}")
configure_file("${INPUT}" "${OUTPUT}.new" @ONLY)
file(COPY_FILE "${OUTPUT}.new" "${OUTPUT}" ONLY_IF_DIFFERENT)
