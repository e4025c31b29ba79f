# The Python package `sepsim`: python/sepsim/__init__.py and the pybind11 module
# sepsim/_core built here, both put into <build>/python/sepsim (PYTHONPATH=<build>/python).
# Built for Debian's interpreter (/usr/bin/python3, with python3-numpy and python3-pandas).
set(Python_EXECUTABLE "${SEPSIM_PYTHON_EXECUTABLE}")
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(package_dir ${PROJECT_BINARY_DIR}/python/sepsim)
# The libraries go into a shared object: position-independent code (their thread-local
# sample buffers, sim/dynamics/sample_table.h, need the general TLS model). The executables
# link the same objects; this costs them nothing measurable (BENCHMARKS.md, "Python").
set_target_properties(sepsim_sim sepsim_io sepsim_optimize PROPERTIES POSITION_INDEPENDENT_CODE ON)
# NO_EXTRAS: no link-time optimisation of the module (it would only re-link the libraries).
pybind11_add_module(sepsim_python MODULE NO_EXTRAS sepsim_module.cc)
set_target_properties(sepsim_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(sepsim_python PRIVATE sepsim::optimize sepsim::io sepsim::sim sepsim_options)
target_compile_definitions(sepsim_python PRIVATE SEPSIM_VERSION="${PROJECT_VERSION}")
configure_file(sepsim/__init__.py ${package_dir}/__init__.py COPYONLY)

if(SEPSIM_BUILD_TESTS)
  file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test ${python_tests})
    get_filename_component(name ${test} NAME_WE)
    add_test(NAME python.${name}
             COMMAND ${Python_EXECUTABLE} -m unittest -v ${name}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(python.${name} PROPERTIES ENVIRONMENT
        "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SEPSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR};SEPSIM_CLI=$<TARGET_FILE:sepsim>;SEPSIM_SHARED_DATA_DIR=${SEPSIM_SHARED_DATA_DIR}")
  endforeach()
endif()

# `pip install .` into a temporary venv with no package index, reusing this build's module
# (tests/pip_install_test.sh; ≈ 10 s). Skipped (exit 77) without pip or venv.
if(SEPSIM_BUILD_TESTS)
  add_test(NAME python.pip_install
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/pip_install_test.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR} ${Python_EXECUTABLE})
  set_tests_properties(python.pip_install PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
