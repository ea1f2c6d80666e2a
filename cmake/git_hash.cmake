# Writes OUT (generated/jetsph/git_hash.hpp) with the source tree's commit, "-dirty" when tracked
# files differ from it, at every build (target jetsph_git_hash in CMakeLists.txt), so the banner,
# snapshots and checkpoints name the commit the binary was built from, not the one it was
# configured at. The file is rewritten only when the text changes: no rebuild otherwise.
# Arguments: -DSOURCE_DIR=... -DOUT=... [-DGIT=path/to/git]
set(hash "unknown")
if(GIT)
  execute_process(COMMAND ${GIT} rev-parse --short=12 HEAD WORKING_DIRECTORY ${SOURCE_DIR}
                  OUTPUT_VARIABLE head OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
  if(rc EQUAL 0 AND head)
    set(hash "${head}")
    execute_process(COMMAND ${GIT} status --porcelain --untracked-files=no WORKING_DIRECTORY ${SOURCE_DIR}
                    OUTPUT_VARIABLE dirty OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(dirty)
      string(APPEND hash "-dirty")
    endif()
  endif()
endif()
set(text "// Generated at build time by cmake/git_hash.cmake — do not edit.\n#pragma once\nnamespace jetsph::build {\ninline constexpr const char* git_hash = \"${hash}\";\n}  // namespace jetsph::build\n")
set(old "")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()
