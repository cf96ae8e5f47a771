# Library examples, built with the CLI (docs/library-guide.md shows them).
foreach(example solve_example train_example spatial_example)
  add_executable(innik_${example} ${example}.cpp)
  target_link_libraries(innik_${example} PRIVATE innik::innik)
  target_compile_options(innik_${example} PRIVATE -Wall -Wextra)
endforeach()
