# Fuzz targets for the file loaders (docs/reliability.md).
#
# Always built: innik_fuzz_replay_<target>, which feeds the seed corpus and
# every input that ever crashed (crashers/<target>/) to the target's entry
# function, registered as a ctest. With -DINNIK_FUZZ=ON (clang only, see
# scripts/sanitize fuzz): innik_fuzz_<target>, the libFuzzer binary.
set(INNIK_FUZZ_TARGETS model dataset urdf)

add_executable(innik_fuzz_make_corpus make_corpus.cpp)
target_link_libraries(innik_fuzz_make_corpus PRIVATE innik::innik)
target_include_directories(innik_fuzz_make_corpus PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_options(innik_fuzz_make_corpus PRIVATE -Wall -Wextra)

foreach(target IN LISTS INNIK_FUZZ_TARGETS)
  add_executable(innik_fuzz_replay_${target} ${target}_fuzz.cpp replay_main.cpp)
  target_link_libraries(innik_fuzz_replay_${target} PRIVATE innik::innik)
  target_include_directories(innik_fuzz_replay_${target} PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
  target_compile_options(innik_fuzz_replay_${target} PRIVATE -Wall -Wextra)
  add_test(NAME fuzz_replay_${target}
    COMMAND innik_fuzz_replay_${target}
      ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target}
      ${CMAKE_CURRENT_SOURCE_DIR}/crashers/${target})
  if(INNIK_FUZZ)
    add_executable(innik_fuzz_${target} ${target}_fuzz.cpp)
    target_link_libraries(innik_fuzz_${target} PRIVATE innik::innik)
    target_include_directories(innik_fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
    target_compile_options(innik_fuzz_${target} PRIVATE -Wall -Wextra -fsanitize=fuzzer)
    target_link_options(innik_fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
