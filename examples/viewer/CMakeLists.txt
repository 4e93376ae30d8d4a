# Browser viewer (issue 14): `unirelo view DIR` (the C++ file server on cpp-httplib, library unirelo_viewer) and the
# static page (web/), bundled at build time with three.js, urdf-loader and uPlot from npm into
# ${CMAKE_CURRENT_BINARY_DIR}/site so it works offline. Tests: label "viewer".
find_package(nlohmann_json REQUIRED)
# cpp-httplib (Debian 12 libcpp-httplib-dev): its pkg-config flags carry the feature defines the
# shared library was built with (they change the layout of its structs), so it is taken from there.
find_package(PkgConfig REQUIRED)
pkg_check_modules(UNIRELO_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

set(UNIRELO_VIEWER_SITE ${CMAKE_CURRENT_BINARY_DIR}/site)
set(UNIRELO_VIEWER_NPM ${CMAKE_CURRENT_BINARY_DIR}/npm)

add_library(unirelo_viewer STATIC src/server.cpp src/paths.cpp)
target_include_directories(unirelo_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(unirelo_viewer PRIVATE nlohmann_json::nlohmann_json PkgConfig::UNIRELO_HTTPLIB unirelo_warnings_relaxed)
target_compile_features(unirelo_viewer PUBLIC cxx_std_17)
target_compile_definitions(unirelo_viewer PRIVATE UNIRELO_VIEWER_SITE_DIR="${UNIRELO_VIEWER_SITE}")

# --- the page: npm ci (lockfile) into the build tree, then esbuild bundles web/app.js ------------
option(UNIRELO_VIEWER_PAGE "Build the viewer page (npm ci + esbuild at build time; needs the npm registry once)" ON)
find_program(UNIRELO_NODE node)
find_program(UNIRELO_NPM npm)
set(_web ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(_web_js ${_web}/app.js ${_web}/rollout.js ${_web}/scene.js ${_web}/plots.js ${_web}/trainlog.js ${_web}/trials.js)
set(_web_static ${_web}/index.html ${_web}/style.css)
set(_urdf ${PROJECT_SOURCE_DIR}/examples/models/g1/g1_29dof.urdf)
set(_page OFF)
if(UNIRELO_VIEWER_PAGE AND UNIRELO_NODE AND UNIRELO_NPM)
  set(_page ON)
  set(_stamp ${UNIRELO_VIEWER_NPM}/node_modules/.unirelo-npm-ci)
  add_custom_command(
    OUTPUT ${_stamp}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${UNIRELO_VIEWER_NPM}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
            ${UNIRELO_VIEWER_NPM}/
    COMMAND ${UNIRELO_NPM} ci --no-audit --no-fund --loglevel=error
    COMMAND ${CMAKE_COMMAND} -E touch ${_stamp}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/npm
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
    COMMENT "viewer: npm ci (three, urdf-loader, uplot, esbuild, puppeteer-core)"
    VERBATIM)
  file(MAKE_DIRECTORY ${UNIRELO_VIEWER_NPM})
  add_custom_command(
    OUTPUT ${UNIRELO_VIEWER_SITE}/app.js ${UNIRELO_VIEWER_SITE}/index.html
    COMMAND ${CMAKE_COMMAND} -E make_directory ${UNIRELO_VIEWER_SITE}/model ${UNIRELO_VIEWER_NPM}/web
    COMMAND ${CMAKE_COMMAND} -E copy ${_web_js} ${UNIRELO_VIEWER_NPM}/web/
    COMMAND ${UNIRELO_VIEWER_NPM}/node_modules/.bin/esbuild ${UNIRELO_VIEWER_NPM}/web/app.js --bundle --format=esm
            --target=es2020 --minify --legal-comments=external --log-level=warning
            --outfile=${UNIRELO_VIEWER_SITE}/app.js
    COMMAND ${CMAKE_COMMAND} -E copy ${UNIRELO_VIEWER_NPM}/node_modules/uplot/dist/uPlot.min.css ${_web_static}
            ${UNIRELO_VIEWER_SITE}/
    COMMAND ${CMAKE_COMMAND} -E copy ${_urdf} ${UNIRELO_VIEWER_SITE}/model/
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/tests/browser_test.cjs
            ${CMAKE_CURRENT_SOURCE_DIR}/tools/filmstrip.cjs ${CMAKE_CURRENT_SOURCE_DIR}/tools/browser.cjs
            ${UNIRELO_VIEWER_NPM}/
    DEPENDS ${_stamp} ${_web_js} ${_web_static} ${_urdf} ${CMAKE_CURRENT_SOURCE_DIR}/tests/browser_test.cjs
            ${CMAKE_CURRENT_SOURCE_DIR}/tools/filmstrip.cjs ${CMAKE_CURRENT_SOURCE_DIR}/tools/browser.cjs
    COMMENT "viewer: bundling the page into ${UNIRELO_VIEWER_SITE}"
    VERBATIM)
  add_custom_target(unirelo_viewer_site ALL DEPENDS ${UNIRELO_VIEWER_SITE}/app.js)
elseif(UNIRELO_VIEWER_PAGE)
  message(STATUS "viewer: node/npm not found: the browser page is not built and the browser test is skipped")
else()
  message(STATUS "viewer: UNIRELO_VIEWER_PAGE=OFF: the browser page and its test are left out")
endif()

if(UNIRELO_BUILD_TESTS)
  find_package(GTest REQUIRED)
  add_executable(viewer_server_test tests/server_test.cpp)
  target_link_libraries(viewer_server_test PRIVATE unirelo_viewer GTest::gtest_main unirelo_warnings_relaxed)
  add_test(NAME viewer_server_test COMMAND viewer_server_test)
  set_tests_properties(viewer_server_test PROPERTIES LABELS "viewer" TIMEOUT 120)

  # The page's pure modules (rollout reader, trial list) against hostile input, in Node: no npm,
  # no browser. Skipped only when node is missing.
  if(UNIRELO_NODE)
    add_test(NAME viewer_page_check COMMAND ${UNIRELO_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/page_check.mjs ${_web})
    set_tests_properties(viewer_page_check PROPERTIES LABELS "viewer" TIMEOUT 60)
  endif()

  # The browser test: headless Chromium (puppeteer-core) against `unirelo view` on a fresh
  # recording. Skipped (exit 77, with the reason) only when node or chromium is missing.
  if(TARGET unirelo_cli AND UNIRELO_VIEWER_PAGE)
    add_test(NAME viewer_browser_test
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/browser_test.sh $<TARGET_FILE:unirelo_cli>
                     ${UNIRELO_VIEWER_SITE} ${UNIRELO_VIEWER_NPM} ${CMAKE_CURRENT_BINARY_DIR}/browser_test)
    set_tests_properties(viewer_browser_test PROPERTIES LABELS "viewer" TIMEOUT 600 SKIP_RETURN_CODE 77
                         RUN_SERIAL TRUE)
  endif()
endif()
