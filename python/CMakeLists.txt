# The Python module `import lincov_mc` (docs/python.md): the extension lincov_mc/_core and the
# package around it, assembled in the build tree (build/python/, what PYTHONPATH names) and
# installed to <prefix>/lib/python3/dist-packages/lincov_mc (Debian's layout for packages).
pybind11_add_module(lincov_mc_python src/module.cpp)
set_target_properties(lincov_mc_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/lincov_mc)
target_link_libraries(lincov_mc_python PRIVATE lincov_mc_app)

set(LINCOV_MC_PYTHON_FILES __init__.py)
foreach(f ${LINCOV_MC_PYTHON_FILES})
  configure_file(lincov_mc/${f} ${CMAKE_CURRENT_BINARY_DIR}/lincov_mc/${f} COPYONLY)
endforeach()

set(LINCOV_MC_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where `cmake --install` puts the Python package lincov_mc (relative to the prefix)")
install(TARGETS lincov_mc_python LIBRARY DESTINATION ${LINCOV_MC_PYTHON_INSTALL_DIR}/lincov_mc)
install(DIRECTORY lincov_mc/ DESTINATION ${LINCOV_MC_PYTHON_INSTALL_DIR}/lincov_mc
        FILES_MATCHING PATTERN "*.py")

if(LINCOV_MC_BUILD_TESTS)
  # pytest (Debian's python3-pytest) from the worktree root, as every test: scenario paths are
  # relative. The CLI's JSON is compared with the module's numbers to the bit.
  add_test(NAME python_module
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_module PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};LINCOV_MC_EXE=$<TARGET_FILE:lincov-mc>"
    TIMEOUT 900 LABELS slow)
endif()

if(LINCOV_MC_BUILD_TESTS)
  # The notebook examples/example_a.ipynb executed by nbconvert (python3-nbconvert,
  # python3-ipykernel, python3-matplotlib): any error in a cell fails the test. The executed copy
  # goes to the build tree; the checked-in notebook is not rewritten.
  add_test(NAME example_a_notebook
    COMMAND ${Python3_EXECUTABLE} -m nbconvert --to notebook --execute
            --ExecutePreprocessor.timeout=600 --output-dir ${CMAKE_CURRENT_BINARY_DIR}/notebook
            ${PROJECT_SOURCE_DIR}/examples/example_a.ipynb
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(example_a_notebook PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};MPLBACKEND=Agg" TIMEOUT 900
    LABELS slow)
endif()
