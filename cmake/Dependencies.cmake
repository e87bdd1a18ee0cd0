# Every third-party library comes from Debian packages (scripts/setup installs them).
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(pugixml REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL REQUIRED)
# Only OpenCV's core/imgproc/imgcodecs packages are installed (libopencv-dev pulls in
# VTK, Qt and more), and they ship no CMake config: link them by name.
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(m core imgproc imgcodecs)
  find_library(OPENCV_${m}_LIB NAMES opencv_${m} REQUIRED)
  add_library(opencv_${m} INTERFACE)
  target_include_directories(opencv_${m} SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
  target_link_libraries(opencv_${m} INTERFACE ${OPENCV_${m}_LIB})
endforeach()
find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # ground-truth.json of the phantom
pkg_check_modules(OPENJPEG REQUIRED IMPORTED_TARGET libopenjp2)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)  # sd_notify for Type=notify units (daemon/)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)  # instance fingerprints (XXH3-128)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)  # the PostgreSQL archive index

# Debian's DCMTK CMake config lists targets that are not all installed; link its
# libraries by name instead, in dependency order.
find_path(DCMTK_INCLUDE_DIR dcmtk/dcmdata/dctk.h REQUIRED)
set(DCMTK_LIBS dcmjpls dcmjpeg ijg8 ijg12 ijg16 dcmimage dcmimgle dcmnet dcmtls dcmdata oflog ofstd)
add_library(dcmtk_debian INTERFACE)
target_include_directories(dcmtk_debian SYSTEM INTERFACE ${DCMTK_INCLUDE_DIR})
target_compile_definitions(dcmtk_debian INTERFACE HAVE_CONFIG_H)
foreach(lib ${DCMTK_LIBS})
  find_library(DCMTK_${lib}_LIB NAMES ${lib} REQUIRED)
  target_link_libraries(dcmtk_debian INTERFACE ${DCMTK_${lib}_LIB})
endforeach()
target_link_libraries(dcmtk_debian INTERFACE ZLIB::ZLIB Threads::Threads)
add_library(DCMTK::debian ALIAS dcmtk_debian)
