# divitor_module(NAME DEPS ...): one static library per core concept folder, built
# from every .cpp in core/NAME, so each concept builds and links on its own.
function(divitor_module name)
  cmake_parse_arguments(M "" "" "DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  set(target divitor_${name})
  if(srcs)
    add_library(${target} STATIC ${srcs})
    target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(${target} PUBLIC ${M_DEPS})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${target} INTERFACE ${M_DEPS})
  endif()
endfunction()

# divitor_test_folder(NAME DEPS ...): one GoogleTest binary test_NAME from
# tests/NAME/*.cpp (tests in *_test.cpp, fixtures beside them); each test case is registered with CTest.
function(divitor_test_folder name)
  cmake_parse_arguments(T "" "" "DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(test_${name} ${srcs})
  target_link_libraries(test_${name} PRIVATE ${T_DEPS} divitor_testing GTest::gtest_main GTest::gmock)
  # The source and build folders reach the tests as compile definitions of
  # divitor_testing (tests/CMakeLists.txt): gtest_discover_tests would split an
  # ENVIRONMENT list and keep only its first entry.
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60)
endfunction()
