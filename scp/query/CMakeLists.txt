# The HTTP(S) XML query endpoint of divitor-scp, as a library the daemon links.
add_library(divitor_query_server STATIC query_server.cpp query_router.cpp burst_log.cpp compressed_reply.cpp
            exam_zip.cpp security_headers.cpp static_files.cpp ops_routes.cpp)
target_include_directories(divitor_query_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(divitor_query_server PUBLIC divitor_protocol divitor_config divitor_archive divitor_metrics divitor_daemon spdlog::spdlog
                      Boost::headers OpenSSL::SSL Threads::Threads)
