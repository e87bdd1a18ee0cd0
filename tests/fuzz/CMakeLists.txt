# libFuzzer targets (configure with -DDIVITOR_FUZZ=ON and CXX=clang++). Run, e.g.:
#   mkdir -p /tmp/corpus && cp tests/fuzz/corpus/* /tmp/corpus/
#   build/fuzz/tests/fuzz/dicom_reader_fuzz -max_total_time=60 -max_len=8192 /tmp/corpus
# corpus/: 16x16 synthetic CT seeds (tests/dicom/dicom_test_support.h) in explicit/implicit
# LE, BE, deflated, bare dataset, RLE, JPEG lossless (fragmented), JPEG-LS.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "DIVITOR_FUZZ needs clang (CXX=clang++): fuzz targets not built")
  return()
endif()

# Coverage and sanitizer instrumentation in the code under test too, not only in the target.
foreach(lib divitor_error divitor_dicom divitor_batch divitor_config divitor_protocol)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
endforeach()

add_executable(dicom_reader_fuzz dicom_reader_fuzz.cpp)
target_compile_options(dicom_reader_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(dicom_reader_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(dicom_reader_fuzz PRIVATE divitor_dicom)

# The XML formats: config, render batch, protocol request / response, exam manifest, series.xml.
#   mkdir -p /tmp/xml-corpus && cp tests/fuzz/xml-corpus/* /tmp/xml-corpus/
#   build/fuzz/tests/fuzz/xml_formats_fuzz -max_total_time=300 -max_len=16384 /tmp/xml-corpus
add_executable(xml_formats_fuzz xml_formats_fuzz.cpp)
target_compile_options(xml_formats_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(xml_formats_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(xml_formats_fuzz PRIVATE divitor_config divitor_batch divitor_protocol divitor_dicom)

# The received-dataset gate of the SCP (core/ingest/dataset_bounds.h) and DCMTK's parse of
# what it lets through, compiled in directly (not the whole ingest library). Seeds: nested
# private sequences in every encoding (tests/ingest/nested_dataset.h) and the CT files above.
#   mkdir -p /tmp/bounds-corpus && cp tests/fuzz/bounds-corpus/* tests/fuzz/corpus/* /tmp/bounds-corpus/
#   build/fuzz/tests/fuzz/dataset_bounds_fuzz -max_total_time=600 -max_len=65536 /tmp/bounds-corpus
add_executable(dataset_bounds_fuzz dataset_bounds_fuzz.cpp ${PROJECT_SOURCE_DIR}/core/ingest/dataset_bounds.cpp
               ${PROJECT_SOURCE_DIR}/core/ingest/deep_stack_call.cpp)
target_include_directories(dataset_bounds_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(dataset_bounds_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(dataset_bounds_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(dataset_bounds_fuzz PRIVATE divitor_error DCMTK::debian ZLIB::ZLIB Threads::Threads)
