# The page: three.js and uPlot from npm, bundled by Vite into ${ROVBENCH_WEB_OUT}, which the server
# reads at start; users need no Node.js at run time. node_modules lives here (git-ignored) and is
# refreshed by `npm ci` only when the lock file changes.
find_program(NPM_EXECUTABLE npm REQUIRED)
find_program(NODE_EXECUTABLE node REQUIRED)
file(GLOB_RECURSE web_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/.package-lock.json
  COMMAND ${NPM_EXECUTABLE} ci --no-audit --no-fund --loglevel=error
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "npm ci: the viewer's packages")
add_custom_command(
  OUTPUT ${ROVBENCH_WEB_OUT}/index.html
  COMMAND ${CMAKE_COMMAND} -E env ROVBENCH_WEB_OUT=${ROVBENCH_WEB_OUT} ${NPM_EXECUTABLE} run --silent build
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/.package-lock.json ${CMAKE_CURRENT_SOURCE_DIR}/index.html
          ${CMAKE_CURRENT_SOURCE_DIR}/vite.config.js ${web_sources}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "vite build: the viewer's page")
add_custom_target(web_page ALL DEPENDS ${ROVBENCH_WEB_OUT}/index.html)
set(NODE_EXECUTABLE ${NODE_EXECUTABLE} PARENT_SCOPE)
