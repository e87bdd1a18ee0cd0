# What both daemons share with systemd (sd_notify: READY, WATCHDOG, STOPPING, RELOADING),
# kept out of core/ (no daemons there).
add_library(divitor_daemon STATIC service_manager.cpp hangup_reload.cpp liveness.cpp)
target_include_directories(divitor_daemon PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(divitor_daemon PUBLIC PkgConfig::SYSTEMD divitor_config divitor_logging spdlog::spdlog)
