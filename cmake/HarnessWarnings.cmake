# SPDX-License-Identifier: MIT
# Every target of ours builds with the same warnings; the tree is kept warning-clean. HARNESS_WERROR=ON (the dev
# preset; CI through the environment variable of the same name, read on a tree's first configure) makes them errors.
option(HARNESS_WERROR "Treat the project's warnings as errors" "$ENV{HARNESS_WERROR}")
function(harness_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
                                           -Wnon-virtual-dtor -Woverloaded-virtual -Wcast-qual -Wformat=2)
  if(HARNESS_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
