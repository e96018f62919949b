# hand_teleop_add_pytest(path [DEPENDENCIES target...] [WORKING_DIRECTORY dir])
#
# Registers a pytest suite (a directory or a file, relative to the package) with catkin's run_tests,
# as Noetic's catkin_add_pytest does (Debian's catkin has only nosetests and gtest): the targets
# run_tests_<pkg>_pytest_<name> (name: the path with '/' as '.', e.g. test.unit), run_tests_<pkg>
# and run_tests run it with the interpreter catkin was configured with (PYTHON_EXECUTABLE, the
# workspace venv) and write JUnit XML to the package's results dir (pytest-<name>.xml). Every
# suite is also part of run_tests_pytest, the unit tests of the whole workspace.
# Exported by hand_teleop_common (CFG_EXTRAS): find_package(hand_teleop_common) under
# CATKIN_ENABLE_TESTING, with a <test_depend>hand_teleop_common</test_depend>.
function(hand_teleop_add_pytest path)
  cmake_parse_arguments(_pytest "" "WORKING_DIRECTORY" "DEPENDENCIES" ${ARGN})
  if(_pytest_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "hand_teleop_add_pytest() called with unused arguments: ${_pytest_UNPARSED_ARGUMENTS}")
  endif()
  get_filename_component(abspath "${path}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
  if(NOT EXISTS "${abspath}")
    message(FATAL_ERROR "hand_teleop_add_pytest() path '${abspath}' was not found")
  endif()
  file(RELATIVE_PATH name "${PROJECT_SOURCE_DIR}" "${abspath}")
  string(REPLACE "/" "." name "${name}")
  set(output_path "${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}")
  set(xml "pytest-${name}.xml")
  set(cmd "${CMAKE_COMMAND} -E make_directory ${output_path}")
  set(cmd ${cmd} "${PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${abspath} --junitxml=${output_path}/${xml}")
  catkin_run_tests_target("pytest" "${name}" "${xml}" COMMAND ${cmd}
    DEPENDENCIES ${_pytest_DEPENDENCIES} WORKING_DIRECTORY ${_pytest_WORKING_DIRECTORY})
  if(NOT TARGET run_tests_pytest)
    add_custom_target(run_tests_pytest)
  endif()
  add_dependencies(run_tests_pytest run_tests_${PROJECT_NAME}_pytest_${name})
endfunction()
