# Writes OUTPUT, a header defining RHEODEM_GIT_REVISION as the source tree's commit
# (short hash, "+dirty" with uncommitted changes to tracked files; "unknown" outside git),
# at every build, and only when it changed (so only what includes it is recompiled).
# Usage: cmake -DSOURCE_DIR=... -DOUTPUT=... -P revision.cmake
execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${SOURCE_DIR}
                OUTPUT_VARIABLE revision OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE failed)
if(failed OR NOT revision)
  set(revision "unknown")
else()
  execute_process(COMMAND git status --porcelain --untracked-files=no WORKING_DIRECTORY ${SOURCE_DIR}
                  OUTPUT_VARIABLE changes OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(changes)
    string(APPEND revision "+dirty")
  endif()
endif()
set(text "// Generated at build time by cmake/revision.cmake.\n#define RHEODEM_GIT_REVISION \"${revision}\"\n")
if(EXISTS ${OUTPUT})
  file(READ ${OUTPUT} old)
endif()
if(NOT old STREQUAL text)
  file(WRITE ${OUTPUT} "${text}")
endif()
