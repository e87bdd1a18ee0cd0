# Every cli/*.cpp is one verb (plus main.cpp and shared argument parsing).
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(divitor ${cli_sources})
target_link_libraries(divitor PRIVATE divitor_core)
# The query/pull clients speak HTTP(S) with Beast and OpenSSL.
target_link_libraries(divitor PRIVATE Boost::headers OpenSSL::SSL Threads::Threads)
