# The Python module (import luxfield, docs/PYTHON.md): pybind11 from Debian, built against the
# interpreter FindPython finds with its development headers, Debian's /usr/bin/python3 first
# (this machine's python3 on PATH may be another). The package is assembled in
# build/python/luxfield (PYTHONPATH=build/python) and installed into that interpreter's
# site-packages by `cmake --install`.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(package ${PROJECT_BINARY_DIR}/python/luxfield)
pybind11_add_module(luxfield_python MODULE NO_EXTRAS module.cpp bind_commands.cpp bind_formats.cpp bind_luminaires.cpp)  # NO_EXTRAS: no LTO, as the layers
target_link_libraries(luxfield_python PRIVATE luxfield_cli)
set_target_properties(luxfield_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${package})
foreach(file __init__.py __init__.pyi py.typed)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/luxfield/${file} ${package}/${file} COPYONLY)
endforeach()

execute_process(COMMAND ${Python_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_paths()['platlib'])"
                OUTPUT_VARIABLE LUXFIELD_PYTHON_SITE OUTPUT_STRIP_TRAILING_WHITESPACE)
set(LUXFIELD_PYTHON_INSTALL_DIR ${LUXFIELD_PYTHON_SITE} CACHE PATH "Where cmake --install puts the luxfield package")
install(TARGETS luxfield_python LIBRARY DESTINATION ${LUXFIELD_PYTHON_INSTALL_DIR}/luxfield)
install(FILES luxfield/__init__.py luxfield/__init__.pyi luxfield/py.typed DESTINATION ${LUXFIELD_PYTHON_INSTALL_DIR}/luxfield)

if(LUXFIELD_BUILD_TESTS)
  # The pytest suite (python/tests) and the examples, headless, through ctest (label unit).
  file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(t ${python_tests})
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME Python.${name} COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t})
    set_tests_properties(Python.${name} PROPERTIES LABELS unit
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;LUXFIELD_BIN=$<TARGET_FILE:luxfield>;LUXFIELD_SOURCE=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg")
  endforeach()
endif()
