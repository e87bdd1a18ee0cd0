# `cmake --install` and `cpack -G DEB`: every binary, the production config, the schemas,
# the systemd units with their sysusers.d/tmpfiles.d entries, and the docs, in FHS places
# (prefix /usr: /usr/bin, /etc/divitor, /usr/lib/systemd/system, /usr/share/doc/divitor).
# cpack (and the package test) installs what is built, without building "all" again.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)
set(DIVITOR_STATE_DIR "${CMAKE_INSTALL_FULL_LOCALSTATEDIR}/lib/divitor")
set(DIVITOR_LOG_DIR "${CMAKE_INSTALL_FULL_LOCALSTATEDIR}/log/divitor")
set(DIVITOR_CONFIG_DIR "${CMAKE_INSTALL_FULL_SYSCONFDIR}/divitor")
set(DIVITOR_INSTALLED_CONFIG "${DIVITOR_CONFIG_DIR}/divitor.xml")
set(DIVITOR_UNIT_DIR "${CMAKE_INSTALL_PREFIX}/lib/systemd/system")
set(DIVITOR_SYSUSERS_FILE "${CMAKE_INSTALL_PREFIX}/lib/sysusers.d/divitor.conf")
set(DIVITOR_TMPFILES_FILE "${CMAKE_INSTALL_PREFIX}/lib/tmpfiles.d/divitor.conf")
set(DIVITOR_PACKAGING_DIR "${PROJECT_BINARY_DIR}/packaging")

install(TARGETS divitor RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The production config: config/divitor.xml (every key at its default, commented) with the
# archive and the log at their FHS places. Derived here, so the two cannot drift apart;
# a replacement that no longer matches stops the configure step.
file(READ ${PROJECT_SOURCE_DIR}/config/divitor.xml divitor_xml)
set(production_xml "${divitor_xml}")
foreach(pair
    "<archive root=\"archive\"|<archive root=\"${DIVITOR_STATE_DIR}\""
    "<log level=\"info\"|<log level=\"info\" file=\"${DIVITOR_LOG_DIR}/{program}.log\"")
  string(REPLACE "|" ";" pair "${pair}")
  list(GET pair 0 from)
  list(GET pair 1 to)
  string(FIND "${production_xml}" "${from}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "cmake/Install.cmake: config/divitor.xml no longer contains '${from}'")
  endif()
  string(REPLACE "${from}" "${to}" production_xml "${production_xml}")
endforeach()
string(REPLACE "Relative paths are relative to the folder of this file."
       "Installed config: the archive in ${DIVITOR_STATE_DIR}, logs in ${DIVITOR_LOG_DIR}." production_xml "${production_xml}")
file(WRITE ${DIVITOR_PACKAGING_DIR}/divitor.xml "${production_xml}")
install(FILES ${DIVITOR_PACKAGING_DIR}/divitor.xml DESTINATION ${DIVITOR_CONFIG_DIR})
install(FILES ${PROJECT_SOURCE_DIR}/config/divitor.xsd ${PROJECT_SOURCE_DIR}/config/protocol.xsd
              ${PROJECT_SOURCE_DIR}/config/render-batch.xsd
        DESTINATION ${CMAKE_INSTALL_DATADIR}/divitor/schema)

foreach(unit divitor-scp.service divitor-renderd.service)
  configure_file(${PROJECT_SOURCE_DIR}/systemd/${unit}.in ${DIVITOR_PACKAGING_DIR}/${unit} @ONLY)
  install(FILES ${DIVITOR_PACKAGING_DIR}/${unit} DESTINATION ${DIVITOR_UNIT_DIR})
endforeach()
configure_file(${PROJECT_SOURCE_DIR}/packaging/sysusers.conf.in ${DIVITOR_PACKAGING_DIR}/sysusers.conf @ONLY)
configure_file(${PROJECT_SOURCE_DIR}/packaging/tmpfiles.conf.in ${DIVITOR_PACKAGING_DIR}/tmpfiles.conf @ONLY)
install(FILES ${DIVITOR_PACKAGING_DIR}/sysusers.conf DESTINATION ${CMAKE_INSTALL_PREFIX}/lib/sysusers.d RENAME divitor.conf)
install(FILES ${DIVITOR_PACKAGING_DIR}/tmpfiles.conf DESTINATION ${CMAKE_INSTALL_PREFIX}/lib/tmpfiles.d RENAME divitor.conf)

install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
if(EXISTS ${PROJECT_SOURCE_DIR}/docs)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} FILES_MATCHING PATTERN "*.md")
endif()

# The Debian package. Its maintainer scripts create the user and the folders (postinst)
# and never delete the archive, not even on purge (postrm).
foreach(script postinst prerm postrm)
  configure_file(${PROJECT_SOURCE_DIR}/packaging/${script}.in ${DIVITOR_PACKAGING_DIR}/deb/${script} @ONLY
                 FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
endforeach()
file(WRITE ${DIVITOR_PACKAGING_DIR}/deb/conffiles "${DIVITOR_INSTALLED_CONFIG}\n")

set(CPACK_PACKAGE_NAME divitor)
set(CPACK_PACKAGE_VENDOR "DIVITOR")
set(CPACK_PACKAGE_CONTACT "DIVITOR maintainers <divitor@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "DICOM node and night render daemon for orthodontic labs")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd | adduser")
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${DIVITOR_PACKAGING_DIR}/deb/postinst ${DIVITOR_PACKAGING_DIR}/deb/prerm ${DIVITOR_PACKAGING_DIR}/deb/postrm
    ${DIVITOR_PACKAGING_DIR}/deb/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_GENERATOR DEB)
include(CPack)
