# Warning flags for duet's own tests, examples and benchmarks; never given to consumers.
add_library(duet_warnings INTERFACE)
target_compile_options(duet_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wshadow $<$<BOOL:${DUET_WERROR}>:-Werror>)
