# masonry_set_warnings(target): project warning flags, PRIVATE only.
function(masonry_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow=local)
  if(MASONRY_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
