# auvlab_write_if_changed(FILE CONTENT): writes FILE only when its content differs, so that a generated
# header that did not change rebuilds nothing. Included by the build-time scripts (cmake -P).
function(auvlab_write_if_changed file content)
  set(old "")
  if(EXISTS "${file}")
    file(READ "${file}" old)
  endif()
  if(NOT old STREQUAL content)
    file(WRITE "${file}" "${content}")
  endif()
endfunction()
