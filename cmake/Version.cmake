# The git revision this build was configured from, for `--version` (core/version).
# Read at configure time: a commit after configuring shows once cmake runs again.
set(DIVITOR_GIT_REVISION "unknown")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} -C ${PROJECT_SOURCE_DIR} describe --always --dirty --abbrev=12
                  OUTPUT_VARIABLE revision RESULT_VARIABLE rc ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(rc EQUAL 0 AND revision)
    set(DIVITOR_GIT_REVISION "${revision}")
  endif()
endif()
message(STATUS "divitor ${PROJECT_VERSION}, git ${DIVITOR_GIT_REVISION}")
