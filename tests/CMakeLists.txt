# Every tests/<area>/*_test.cc is one test program, linked against all of
# avslam and the shared test support; ctest runs each gtest case.
file(GLOB _support_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cc)
add_library(avslam_test_support STATIC ${_support_srcs})
target_include_directories(avslam_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(avslam_test_support PUBLIC avslam::tools GTest::gtest)
# AVSLAM_SOURCE_DIR / AVSLAM_BINARY_DIR come from the generated avslam_build_paths.h.
target_include_directories(avslam_test_support PUBLIC ${PROJECT_BINARY_DIR}/generated)
avslam_set_target_defaults(avslam_test_support)

file(GLOB_RECURSE _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(_t ${_tests})
  get_filename_component(_name ${_t} NAME_WE)
  get_filename_component(_dir ${_t} DIRECTORY)
  get_filename_component(_area ${_dir} NAME)
  set(_exe ${_area}_${_name})
  add_executable(${_exe} ${_t})
  target_link_libraries(${_exe} PRIVATE avslam_test_support GTest::gtest_main GTest::gmock)
  avslam_set_target_defaults(${_exe})
  gtest_discover_tests(${_exe} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                       DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${_area})
endforeach()

# Tests that run the installed tree or the command line are plain scripts.
file(GLOB _script_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scripts/*.sh)
foreach(_s ${_script_tests})
  get_filename_component(_name ${_s} NAME_WE)
  add_test(NAME script_${_name} COMMAND bash ${_s} ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(script_${_name} PROPERTIES LABELS scripts SKIP_RETURN_CODE 77)
endforeach()

# The OpenMP scope test opens OpenMP regions of its own.
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  target_link_libraries(core_openmp_scope_test PRIVATE OpenMP::OpenMP_CXX)
else()
  set_target_properties(core_openmp_scope_test PROPERTIES EXCLUDE_FROM_ALL ON)
  message(STATUS "avslam: no OpenMP for ${CMAKE_CXX_COMPILER_ID}; core_openmp_scope_test not built")
endif()
