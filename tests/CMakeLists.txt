# One GoogleTest binary with every test_*.cpp in this folder, registered with
# CTest test by test. GUI tests (under Xvfb) live in gui/.
file(GLOB PATHVIEW_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(pathview_tests ${PATHVIEW_TEST_SOURCES} test_util.cpp test_util.h accuracy_util.cpp accuracy_util.h)
target_include_directories(pathview_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pathview_tests PRIVATE pathview_app GTest::gtest_main PkgConfig::STB)
target_compile_definitions(pathview_tests PRIVATE
  PATHVIEW_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets"
  PATHVIEW_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  PATHVIEW_EXE="$<TARGET_FILE:pathview>")
add_dependencies(pathview_tests pathview)
include(GoogleTest)
gtest_discover_tests(pathview_tests DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)

# The install rule: install into a fresh prefix, then run the installed
# executable from another folder.
add_test(NAME Install.RunsFromAnotherFolder
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-test
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(Install.RunsFromAnotherFolder PROPERTIES TIMEOUT 300)

# The documents: no tracked line tells how the project was made or names a
# developer's machine; every example command of README.md and docs/*.md runs.
add_test(NAME Tree.DescribesItself
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tree_describes_itself.sh ${PROJECT_SOURCE_DIR})
# The examples run in the Release suite, not again under the sanitizers.
if(PATHVIEW_BUILD_VIEWER AND PATHVIEW_SANITIZE STREQUAL "")
  add_test(NAME Docs.ExamplesRun
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs_examples.sh $<TARGET_FILE:pathview> ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/docs-examples)
  set_tests_properties(Docs.ExamplesRun PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/gui/CMakeLists.txt AND PATHVIEW_BUILD_VIEWER)
  add_subdirectory(gui)
endif()
