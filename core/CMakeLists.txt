# One static library per concept (see cmake/DivitorModule.cmake); divitor_core links them all.
divitor_module(error DEPS spdlog::spdlog)
# The vocabulary: what a UID and plain text are, each rule written once.
divitor_module(vocabulary)
divitor_module(geometry DEPS divitor_error)
divitor_module(image DEPS divitor_geometry ZLIB::ZLIB PNG::PNG)
divitor_module(dicom DEPS divitor_image DCMTK::debian PkgConfig::OPENJPEG pugixml::pugixml)
divitor_module(phantom DEPS divitor_dicom divitor_mesh nlohmann_json::nlohmann_json)
divitor_module(config DEPS divitor_error divitor_vocabulary divitor_batch pugixml::pugixml)
divitor_module(batch DEPS divitor_error divitor_vocabulary pugixml::pugixml)
divitor_module(archive DEPS divitor_vocabulary divitor_batch divitor_config SQLite::SQLite3 PkgConfig::LIBPQ OpenSSL::Crypto)
divitor_module(contour DEPS divitor_image opencv_core opencv_imgproc)
divitor_module(mesh DEPS divitor_geometry opencv_core opencv_imgcodecs)
divitor_module(surface DEPS divitor_contour divitor_mesh)
divitor_module(ortho DEPS divitor_surface divitor_dicom divitor_batch)
divitor_module(protocol DEPS divitor_dicom divitor_archive pugixml::pugixml ZLIB::ZLIB)
divitor_module(ingest DEPS divitor_vocabulary divitor_archive divitor_dicom divitor_config divitor_batch PkgConfig::XXHASH ZLIB::ZLIB)
divitor_module(render DEPS divitor_ingest divitor_surface divitor_mesh divitor_ortho divitor_protocol divitor_image)
divitor_module(logging DEPS divitor_config spdlog::spdlog DCMTK::debian)
divitor_module(version)
divitor_module(metrics DEPS divitor_error)
# Backup, restore and verification of an archive (divitor archive ...).
divitor_module(maintenance DEPS divitor_archive divitor_ingest divitor_protocol divitor_batch)
target_compile_definitions(divitor_version PRIVATE DIVITOR_VERSION="${PROJECT_VERSION}"
                           DIVITOR_GIT_REVISION="${DIVITOR_GIT_REVISION}")
# The config a daemon or verb reads without --config (core/config/config_location.h).
target_compile_definitions(divitor_config PRIVATE
                           DIVITOR_INSTALLED_CONFIG="${CMAKE_INSTALL_FULL_SYSCONFDIR}/divitor/divitor.xml")

add_library(divitor_core INTERFACE)
target_link_libraries(divitor_core INTERFACE
  divitor_error divitor_vocabulary divitor_geometry divitor_image divitor_dicom divitor_phantom divitor_config
  divitor_batch divitor_archive divitor_contour divitor_mesh divitor_surface divitor_ortho
  divitor_protocol divitor_ingest divitor_render divitor_logging divitor_version divitor_metrics divitor_maintenance)
