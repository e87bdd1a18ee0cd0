# The fuzz harnesses are built in every build: the SCP tests replay the corpora through them
# (tests/scp/scp_fuzz_corpus_test.cpp). The libFuzzer targets need -DDIVITOR_FUZZ=ON and
# clang, in a build folder of their own (docs/storage-scp.md, "libFuzzer over the association"):
#   CC=clang-14 CXX=clang++-14 cmake -S . -B build/fuzz -DDIVITOR_FUZZ=ON
#   cmake --build build/fuzz --target scp_session_fuzz received_dataset_fuzz
add_library(divitor_fuzz_harness STATIC scp_session.cpp received_dataset.cpp)
target_include_directories(divitor_fuzz_harness PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(divitor_fuzz_harness PUBLIC divitor_scp_server divitor_ingest divitor_archive divitor_metrics)

if(NOT DIVITOR_FUZZ)
  # Fuzzer inputs replayed in an ordinary build, without sanitizers: fuzz/replay.cpp.
  add_executable(divitor-fuzz-replay replay.cpp)
  target_link_libraries(divitor-fuzz-replay PRIVATE divitor_fuzz_harness)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DIVITOR_FUZZ needs clang with libFuzzer (CC=clang-14 CXX=clang++-14), in a build folder of its own")
endif()

# Coverage (libFuzzer's edge counters) and ASan/UBSan in every DIVITOR library the two
# targets reach. Debian's DCMTK, SQLite, zlib and libstdc++ come prebuilt by gcc: no
# coverage there; ASan still sees their heap calls through its interceptors.
set(DIVITOR_FUZZ_INSTRUMENT -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
foreach(lib divitor_fuzz_harness divitor_scp_server divitor_ingest divitor_archive divitor_dicom divitor_image
            divitor_geometry divitor_config divitor_batch divitor_vocabulary divitor_error divitor_metrics divitor_logging divitor_daemon)
  target_compile_options(${lib} PRIVATE ${DIVITOR_FUZZ_INSTRUMENT})
endforeach()
foreach(target scp_session_fuzz received_dataset_fuzz)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${target} PRIVATE divitor_fuzz_harness)
endforeach()
