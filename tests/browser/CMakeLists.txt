# Browser tests (label browser): node scripts driving Debian's chromium headless through
# puppeteer-core (installed by tests/browser/install.sh into the build tree). Each skips, as
# ctest's "Not Run", only when chromium is absent (run.sh exits 77).
set(browser_tests annotate_test annotate_frames_test report_view_test)
foreach(name IN LISTS browser_tests)
  add_test(NAME browser.${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${PROJECT_BINARY_DIR} ${name}.js)
  set_tests_properties(browser.${name} PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 120)
endforeach()
