# divitor-scp: the Storage SCP daemon, a thin shell around core/ingest. Its association
# handling is a library of its own, so that the fuzzer (fuzz/) drives the same code.
add_library(divitor_scp_server STATIC scp_metrics.cpp storage_service.cpp storage_worker.cpp storage_server.cpp
            series_tracker_loop.cpp acceptor_network.cpp dataset_output_stream.cpp
            associate_request_wait.cpp association_teardown.cpp)
target_include_directories(divitor_scp_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(divitor_scp_server PUBLIC OpenSSL::SSL divitor_ingest divitor_config divitor_archive divitor_logging
                      divitor_daemon divitor_metrics spdlog::spdlog Threads::Threads)
add_executable(divitor-scp main.cpp)
target_link_libraries(divitor-scp PRIVATE divitor_scp_server divitor_version)
install(TARGETS divitor-scp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The HTTP(S) XML query endpoint (scp/query).
add_subdirectory(query)
target_link_libraries(divitor-scp PRIVATE divitor_query_server)
