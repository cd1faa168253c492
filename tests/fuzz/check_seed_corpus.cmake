# ctest fuzz.seed_corpus_is_current: the generated seeds in corpus/ are what fuzz_seed_corpus
# writes now, byte for byte (a wire type that gained a field left seeds that no longer decode).
# The run log is left out: SQLite writes its own bytes on each run.
# Usage: cmake -DGENERATOR=... -DCORPUS=... -DOUT=... -P check_seed_corpus.cmake
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${GENERATOR} ${OUT} RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "fuzz_seed_corpus failed: ${result}")
endif()
file(GLOB_RECURSE generated RELATIVE ${OUT} ${OUT}/*)
list(FILTER generated EXCLUDE REGEX "\\.db3$")
list(LENGTH generated count)
if(count EQUAL 0)
  message(FATAL_ERROR "fuzz_seed_corpus wrote nothing to ${OUT}")
endif()
set(stale)
foreach(seed IN LISTS generated)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/${seed} ${CORPUS}/${seed}
                  RESULT_VARIABLE differs)
  if(NOT differs EQUAL 0)
    list(APPEND stale ${seed})
  endif()
endforeach()
if(stale)
  message(FATAL_ERROR "stale seeds in ${CORPUS}: ${stale}; run build/tests/bin/fuzz_seed_corpus "
                      "tests/fuzz/corpus from the source tree")
endif()
message(STATUS "${count} generated seeds are current")
