# Warnings and sanitizers for every target of the project (not for users of the installed SDK).
set(TSEASL_BASE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align
  -Woverloaded-virtual -Wformat=2 -Wimplicit-fallthrough)
# Arithmetic conversions are checked in product code; test arithmetic mixes types freely.
set(TSEASL_CONVERSION_WARNINGS -Wold-style-cast -Wconversion -Wsign-conversion -Wdouble-promotion)
add_library(tseasl_compile_options INTERFACE)
target_compile_options(tseasl_compile_options INTERFACE ${TSEASL_BASE_WARNINGS} ${TSEASL_CONVERSION_WARNINGS})
add_library(tseasl_test_compile_options INTERFACE)
target_compile_options(tseasl_test_compile_options INTERFACE ${TSEASL_BASE_WARNINGS})
if(TSEASL_WARNINGS_AS_ERRORS)
  target_compile_options(tseasl_compile_options INTERFACE -Werror)
  target_compile_options(tseasl_test_compile_options INTERFACE -Werror)
endif()

if(TSEASL_SANITIZE AND TSEASL_TSAN)
  message(FATAL_ERROR "TSEASL_SANITIZE and TSEASL_TSAN cannot be combined")
endif()
if(TSEASL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TSEASL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TSEASL_FUZZ needs Clang (libFuzzer): configure with CXX=clang++")
  endif()
  if(TSEASL_SANITIZE OR TSEASL_TSAN)
    message(FATAL_ERROR "TSEASL_FUZZ builds with ASan and UBSan itself")
  endif()
  # Everything instrumented for coverage and checked; the harnesses link libFuzzer's main. (Not
  # UBSan's vptr check: it takes the generated protobuf classes, whose base classes live in
  # Debian's libprotobuf built by GCC, for objects of the wrong type.)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined -fno-sanitize=vptr)
endif()
if(TSEASL_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# Project-internal helper: apply the warning set to a target without exporting it.
function(tseasl_warnings target)
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:tseasl_compile_options>)
endfunction()
