# SPDX-License-Identifier: MIT
# Writes OUTPUT from TEMPLATE with PROJECT_VERSION and the git revision of SOURCE_DIR (plus "-dirty" when the
# work tree has uncommitted changes), rewriting the file only when its content changes.
find_package(Git QUIET)
set(HARNESS_GIT_REVISION "")
if(GIT_FOUND AND EXISTS ${SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD WORKING_DIRECTORY ${SOURCE_DIR}
                  OUTPUT_VARIABLE HARNESS_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  execute_process(COMMAND ${GIT_EXECUTABLE} status --porcelain --untracked-files=no WORKING_DIRECTORY ${SOURCE_DIR}
                  OUTPUT_VARIABLE dirty OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(HARNESS_GIT_REVISION AND dirty)
    set(HARNESS_GIT_REVISION "${HARNESS_GIT_REVISION}-dirty")
  endif()
endif()
if(HARNESS_GIT_REVISION)
  set(HARNESS_VERSION_STRING "${PROJECT_VERSION} (git ${HARNESS_GIT_REVISION})")
else()
  set(HARNESS_VERSION_STRING "${PROJECT_VERSION}")
endif()
configure_file(${TEMPLATE} ${OUTPUT}.new @ONLY)
file(COPY_FILE ${OUTPUT}.new ${OUTPUT} ONLY_IF_DIFFERENT)
file(REMOVE ${OUTPUT}.new)
