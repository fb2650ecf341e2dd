# Tests that cross layers or drive the CLI binary (the per-layer unit tests sit beside the code).
add_executable(cli_tests cli_test.cpp rayfile_test.cpp)
target_link_libraries(cli_tests PRIVATE luxfield_acquire luxfield_process luxfield_photometry luxfield_render GTest::gtest GTest::gtest_main)
target_compile_definitions(cli_tests PRIVATE LUXFIELD_BIN="$<TARGET_FILE:luxfield>" LUXFIELD_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
add_dependencies(cli_tests luxfield)
gtest_discover_tests(cli_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# The capture folder from the camera simulator (acquire) through processing (process).
add_executable(pipeline_tests capture_test.cpp)
add_executable(pipeline_stattests capture_stattest.cpp)
foreach(target pipeline_tests pipeline_stattests)
  target_link_libraries(${target} PRIVATE luxfield_acquire luxfield_process GTest::gtest GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE LUXFIELD_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
endforeach()
gtest_discover_tests(pipeline_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
gtest_discover_tests(pipeline_stattests PROPERTIES LABELS statistical DISCOVERY_TIMEOUT 60)

# The layering of docs/ARCHITECTURE.md, checked on every #include.
add_test(NAME Architecture.LayersOnlyLookDown
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
set_tests_properties(Architecture.LayersOnlyLookDown PROPERTIES LABELS unit)

# Every test a document cites exists (scripts/check_doc_tests.py).
add_test(NAME Docs.CitedTestsExist COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check_doc_tests.py ${PROJECT_SOURCE_DIR})
set_tests_properties(Docs.CitedTestsExist PROPERTIES LABELS unit)

# Every C++ file is formatted by .clang-format (make format; scripts/format.sh --check).
add_test(NAME Format.TreeIsFormatted COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/format.sh --check)
set_tests_properties(Format.TreeIsFormatted PROPERTIES LABELS unit)

# The demo's report in headless Chromium (label `report`, part of `make test`): the quick demo
# writes it, scripts/check_report.sh checks that it loads without errors with every image.
add_test(NAME Report.DemoReportLoadsInChromium
         COMMAND bash -c "rm -rf \"$1\" && \"$0\" --quiet demo --quick --out \"$1\" && bash \"$2\" \"$1/report.html\""
                 $<TARGET_FILE:luxfield> ${CMAKE_CURRENT_BINARY_DIR}/report_demo ${PROJECT_SOURCE_DIR}/scripts/check_report.sh)
# Under ASan + UBSan (make test SANITIZE=1) the quick demo runs several times slower.
if(LUXFIELD_SANITIZE)
  set(report_timeout 5400)
else()
  set(report_timeout 900)
endif()
set_tests_properties(Report.DemoReportLoadsInChromium PROPERTIES LABELS report TIMEOUT ${report_timeout})

# The documents run as written (scripts/check_docs.py, docs/RELIABILITY.md): every option a
# command in README.md and docs/*.md names exists (label unit, seconds); and every command runs
# from a scratch root after the quick demo, within 3 times its stated time (label docs, about 20
# minutes: `make test-all`), alone (its time rule needs the machine to itself).
add_test(NAME Docs.OptionsExist
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_docs.py --options-only
                 --bin $<TARGET_FILE:luxfield>)
set_tests_properties(Docs.OptionsExist PROPERTIES LABELS unit)
add_test(NAME Docs.RunAsWritten
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_docs.py
                 --bin $<TARGET_FILE:luxfield> --python-path ${PROJECT_BINARY_DIR}/python)
set_tests_properties(Docs.RunAsWritten PROPERTIES LABELS docs TIMEOUT 3600 RUN_SERIAL TRUE)
