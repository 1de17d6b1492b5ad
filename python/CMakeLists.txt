# The Python module: `import mot3d`. Built against Debian's /usr/bin/python3 by default.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the module is built for")
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 2.6 CONFIG REQUIRED)

pybind11_add_module(mot3d_python MODULE NO_EXTRAS
  src/module.cpp
  src/geometry.cpp
  src/track.cpp
  src/eval.cpp
  src/waymo.cpp)
set_target_properties(mot3d_python PROPERTIES OUTPUT_NAME _mot3d
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/mot3d)
target_link_libraries(mot3d_python PRIVATE mot3d fmt::fmt mot3d_warnings)

# The pure-Python part of the package sits beside the extension in the build tree, so
# PYTHONPATH=build/python imports the package as it will be installed.
set(MOT3D_PY_FILES __init__.py __init__.pyi py.typed)
foreach(f ${MOT3D_PY_FILES})
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/mot3d/${f} ${CMAKE_BINARY_DIR}/python/mot3d/${f} COPYONLY)
endforeach()

# Relative to CMAKE_INSTALL_PREFIX: with the default /usr/local this is on Debian python3's sys.path
# (/usr/local/lib/python3.X/dist-packages); with another prefix, add PREFIX/<this> to PYTHONPATH.
set(MOT3D_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the mot3d Python package (relative to the prefix, or absolute)")
install(TARGETS mot3d_python LIBRARY DESTINATION ${MOT3D_PYTHON_INSTALL_DIR}/mot3d COMPONENT python)
foreach(f ${MOT3D_PY_FILES})
  install(FILES mot3d/${f} DESTINATION ${MOT3D_PYTHON_INSTALL_DIR}/mot3d COMPONENT python)
endforeach()

if(MOT3D_BUILD_TESTS)
  set(MOT3D_PY_TEST_ENV "PYTHONPATH=${CMAKE_BINARY_DIR}/python;MOT3D_CLI=$<TARGET_FILE:mot3d_cli>;MOT3D_DEFAULT_DATA=${PROJECT_SOURCE_DIR}/../shared/data;MOT3D_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  set(MOT3D_PY_TEST_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/examples/tests)
  if(MOT3D_SANITIZERS)
    # An instrumented extension loads into the uninstrumented python3 when the sanitizer runtimes come
    # first: preload them. Python's own allocations at exit are not leaks of ours (detect_leaks=0), and its
    # small-object allocator would hide heap errors from ASan (PYTHONMALLOC=malloc). The examples' Dask
    # cluster (worker processes) is left to the Release run.
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE MOT3D_LIBASAN
                    OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so OUTPUT_VARIABLE MOT3D_LIBUBSAN
                    OUTPUT_STRIP_TRAILING_WHITESPACE)
    string(APPEND MOT3D_PY_TEST_ENV ";LD_PRELOAD=${MOT3D_LIBASAN} ${MOT3D_LIBUBSAN};PYTHONMALLOC=malloc"
           ";ASAN_OPTIONS=detect_leaks=0:abort_on_error=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
    set(MOT3D_PY_TEST_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  endif()
  add_test(NAME python_tests COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${MOT3D_PY_TEST_DIRS})
  set_tests_properties(python_tests PROPERTIES ENVIRONMENT "${MOT3D_PY_TEST_ENV}" TIMEOUT 1200)
  if(NOT MOT3D_SANITIZERS)
    # `pip install .` of a copy of the sources (builds the extension once more, in Release).
    add_test(NAME python_pip_install COMMAND ${PROJECT_SOURCE_DIR}/tests/python_package/pip_install_test.sh
                                             ${PROJECT_SOURCE_DIR} ${Python3_EXECUTABLE})
    set_tests_properties(python_pip_install PROPERTIES TIMEOUT 1200)
  endif()
endif()
