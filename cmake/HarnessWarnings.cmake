# SPDX-License-Identifier: MIT
# Every target of ours builds with the same warnings; the tree is kept warning-clean.
function(harness_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
                                           -Wnon-virtual-dtor -Woverloaded-virtual -Wcast-qual -Wformat=2)
endfunction()
