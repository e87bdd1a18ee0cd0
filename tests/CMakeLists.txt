include(GoogleTest)

add_library(divitor_testing STATIC testing/testing.cpp)
target_include_directories(divitor_testing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(divitor_testing PUBLIC GTest::gtest)
target_compile_definitions(divitor_testing PRIVATE
  DIVITOR_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}" DIVITOR_BINARY_DIR_DEFAULT="${PROJECT_BINARY_DIR}")

# One test binary per folder (tests/NAME/*_test.cpp → test_NAME), mirroring core/.
divitor_test_folder(error DEPS divitor_error)
divitor_test_folder(geometry DEPS divitor_geometry)
divitor_test_folder(dicom DEPS divitor_dicom)
divitor_test_folder(image DEPS divitor_image divitor_dicom)
divitor_test_folder(phantom DEPS divitor_phantom divitor_dicom)
divitor_test_folder(config DEPS divitor_config)
divitor_test_folder(batch DEPS divitor_batch)
divitor_test_folder(archive DEPS divitor_archive)
divitor_test_folder(contour DEPS divitor_contour)
divitor_test_folder(mesh DEPS divitor_mesh)
divitor_test_folder(surface DEPS divitor_surface divitor_phantom)
divitor_test_folder(ortho DEPS divitor_ortho divitor_phantom)
divitor_test_folder(protocol DEPS divitor_protocol)
divitor_test_folder(ingest DEPS divitor_ingest divitor_archive)
divitor_test_folder(render DEPS divitor_render divitor_archive)
divitor_test_folder(logging DEPS divitor_logging)
divitor_test_folder(metrics DEPS divitor_metrics)
# Integration tests start the real binaries; they need them built first.
divitor_test_folder(cli DEPS divitor_core)
divitor_test_folder(scp DEPS divitor_core)
divitor_test_folder(renderd DEPS divitor_core)
divitor_test_folder(query DEPS divitor_core)
# Install and package tests: cmake --install and cpack of this build tree.
divitor_test_folder(install DEPS divitor_config)
# Operations: health, metrics, the disk floor, systemd notifications, backups (issue 23).
divitor_test_folder(ops DEPS divitor_core)
foreach(folder cli scp renderd query mesh install ops)
  if(TARGET test_${folder})
    add_dependencies(test_${folder} divitor)
    foreach(bin divitor-scp divitor-renderd)
      if(TARGET ${bin})
        add_dependencies(test_${folder} ${bin})
      endif()
    endforeach()
  endif()
endforeach()

# The occlusion tests also run `divitor occlude`.
if(TARGET test_ortho)
  add_dependencies(test_ortho divitor)
endif()

if(DIVITOR_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
