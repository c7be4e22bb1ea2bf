# auvlab_warnings(TARGET): warnings for auvlab's own code; -Werror when AUVLAB_WERROR is on.
# Third-party headers are included as SYSTEM so their warnings never fail our build.
function(auvlab_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wold-style-cast -Wcast-align -Woverloaded-virtual
                                           # g++ 12 false positive on std::string operator+ at -O3 (GCC PR 105329)
                                           $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
  if(AUVLAB_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
