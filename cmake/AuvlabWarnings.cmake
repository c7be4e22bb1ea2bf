# auvlab_warnings(TARGET): warnings for auvlab's own code; -Werror when AUVLAB_WERROR is on.
# Third-party headers are included as SYSTEM so their warnings never fail our build.
function(auvlab_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wold-style-cast -Wcast-align -Woverloaded-virtual)
  if(AUVLAB_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
