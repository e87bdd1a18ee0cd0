# divitor-scp: the Storage SCP daemon, a thin shell around core/ingest.
add_executable(divitor-scp main.cpp scp_metrics.cpp storage_service.cpp storage_worker.cpp storage_server.cpp
               series_tracker_loop.cpp acceptor_network.cpp dataset_output_stream.cpp
               associate_request_wait.cpp association_teardown.cpp)
target_link_libraries(divitor-scp PRIVATE OpenSSL::SSL divitor_ingest divitor_config divitor_archive divitor_logging divitor_version divitor_daemon divitor_metrics spdlog::spdlog Threads::Threads)
install(TARGETS divitor-scp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The HTTP(S) XML query endpoint (scp/query).
add_subdirectory(query)
target_link_libraries(divitor-scp PRIVATE divitor_query_server)
