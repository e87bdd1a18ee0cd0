cmake_minimum_required(VERSION 3.25)
project(divitor VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(DIVITOR_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(DIVITOR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DIVITOR_FUZZ "Build libFuzzer targets (needs clang)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion)
if(DIVITOR_WERROR)
  add_compile_options(-Werror)
endif()
if(DIVITOR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # GCC 12's flow warnings see the sanitizers' instrumentation and misfire inside libstdc++
  # (std::regex's std::function, std::fill's memset): warnings, not errors, in these builds.
  add_compile_options(-Wno-error=maybe-uninitialized -Wno-error=stringop-overflow)
  add_link_options(-fsanitize=address,undefined)
endif()

# Installed like a Debian package by default (/usr/bin, /etc/divitor, /var/lib/divitor):
# the config path compiled into the binaries follows the prefix (cmake/Install.cmake).
if(CMAKE_INSTALL_PREFIX_INITIALIZED_TO_DEFAULT)
  set(CMAKE_INSTALL_PREFIX /usr CACHE PATH "" FORCE)
endif()
include(GNUInstallDirs)

include(cmake/Dependencies.cmake)
include(cmake/DivitorModule.cmake)
include(cmake/Version.cmake)

add_subdirectory(core)
add_subdirectory(cli)
add_subdirectory(daemon)
foreach(dir scp renderd web)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
# The fuzz harnesses over the SCP (and, with DIVITOR_FUZZ, the libFuzzer targets).
add_subdirectory(fuzz)

# bench/scale's helper (built only on request: its target is EXCLUDE_FROM_ALL).
add_subdirectory(bench/scale)

include(cmake/Install.cmake)

enable_testing()
add_subdirectory(tests)
