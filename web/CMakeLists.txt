# The clinic's viewer (docs/viewer.md): `npm ci` from the lockfile (into web/node_modules),
# then esbuild bundles src/ into ${CMAKE_BINARY_DIR}/web/site (index.html, app/viewer.js,
# app/viewer.css and their .gz), the folder <query web> points divitor-scp at.
find_program(DIVITOR_NPM npm REQUIRED)
find_program(DIVITOR_NODE node REQUIRED)

set(web_stamp ${CMAKE_CURRENT_BINARY_DIR}/npm-ci.stamp)
add_custom_command(
  OUTPUT ${web_stamp}
  COMMAND ${DIVITOR_NPM} ci --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${web_stamp}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  COMMENT "web: npm ci (pinned by package-lock.json)"
  VERBATIM)

file(GLOB web_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*)
set(web_out ${CMAKE_CURRENT_BINARY_DIR}/site)
add_custom_command(
  OUTPUT ${web_out}/index.html ${web_out}/app/viewer.js ${web_out}/app/viewer.css
  COMMAND ${DIVITOR_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs --out ${web_out}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  DEPENDS ${web_stamp} ${web_sources} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs
  COMMENT "web: bundling the viewer into ${web_out}"
  VERBATIM)
add_custom_target(web ALL DEPENDS ${web_out}/index.html ${web_out}/app/viewer.js ${web_out}/app/viewer.css)
