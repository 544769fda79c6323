# ASan + UBSan for build-asan/ (scripts/configure.sh; clang, with the fuzz build's coverage
# instrumentation) and the fuzz build (MASONRY_FUZZ, CMakeLists.txt). Every UBSan check aborts,
# except `vptr`, which stays recoverable so that tests/ubsan.supp can silence the one cast inside
# CGAL's own headers that clang flags; UBSAN_OPTIONS=halt_on_error=1 stops at any other.
set(MASONRY_UBSAN_RECOVER -fno-sanitize-recover=undefined)
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  list(APPEND MASONRY_UBSAN_RECOVER -fsanitize-recover=vptr)
endif()
if(MASONRY_ENABLE_SANITIZERS AND NOT MASONRY_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer ${MASONRY_UBSAN_RECOVER})
  add_link_options(-fsanitize=address,undefined)
endif()
