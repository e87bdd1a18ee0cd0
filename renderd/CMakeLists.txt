# divitor-renderd: the render daemon, a thin shell around core/render.
add_executable(divitor-renderd main.cpp render_daemon.cpp worker_process.cpp worker_main.cpp local_clock.cpp)
target_link_libraries(divitor-renderd PRIVATE divitor_render divitor_archive divitor_config divitor_logging divitor_version divitor_daemon
                      spdlog::spdlog Threads::Threads)
install(TARGETS divitor-renderd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
