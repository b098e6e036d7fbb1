# INTERFACE targets that carry warnings and sanitizer flags, so no global CMAKE_CXX_FLAGS are needed.
add_library(leverarm_warnings INTERFACE)
target_compile_options(leverarm_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wdouble-promotion
  -Wimplicit-fallthrough
  $<$<BOOL:${LEVERARM_WERROR}>:-Werror>)

add_library(leverarm_sanitizers INTERFACE)
if(LEVERARM_FUZZ)
  # Coverage for libFuzzer in every library; the fuzz targets link -fsanitize=fuzzer themselves.
  target_compile_options(leverarm_sanitizers INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
    -fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/fuzz/sanitizer.ignorelist
    -fsanitize-coverage-ignorelist=${PROJECT_SOURCE_DIR}/fuzz/coverage.ignorelist)
  target_link_options(leverarm_sanitizers INTERFACE -fsanitize=address,undefined)
elseif(LEVERARM_SANITIZE)
  target_compile_options(leverarm_sanitizers INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(leverarm_sanitizers INTERFACE -fsanitize=address,undefined)
endif()
