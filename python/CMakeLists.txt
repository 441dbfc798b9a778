# The Python package elbow: the compiled extension elbow/_elbow*.so (elbow_module.cpp) beside
# the pure-Python layer (elbow/*.py), laid out in build/python/elbow so that
# PYTHONPATH=build/python imports it; `cmake --install` puts the same package into the
# interpreter's site-packages.
#
# Debian's interpreter carries the packages the module and its tests use (python3-numpy,
# python3-pytest, python3-matplotlib); another python3 earlier on PATH (pyenv) would lack them.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the elbow module")
endif()
# NumPy: pybind11's array API needs no NumPy headers, but the module needs NumPy at run time.
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG REQUIRED)

set(ELBOW_PY_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/elbow)
pybind11_add_module(elbow_python NO_EXTRAS elbow_module.cpp)
set_target_properties(elbow_python PROPERTIES OUTPUT_NAME _elbow LIBRARY_OUTPUT_DIRECTORY ${ELBOW_PY_PACKAGE_DIR})
target_link_libraries(elbow_python PRIVATE elbow_frontend)

file(GLOB ELBOW_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/elbow/*.py)
foreach(src ${ELBOW_PY_SOURCES})
  get_filename_component(name ${src} NAME)
  configure_file(${src} ${ELBOW_PY_PACKAGE_DIR}/${name} COPYONLY)
endforeach()

# Into the interpreter's site-packages for locally installed packages (sysconfig's platlib: on
# Debian /usr/local/lib/python3.X/dist-packages, beside and not inside the dpkg-managed
# /usr/lib/python3/dist-packages), or anywhere else with -DELBOW_PYTHON_INSTALL_DIR=DIR.
execute_process(COMMAND ${Python_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_path('platlib'))"
                OUTPUT_VARIABLE ELBOW_PYTHON_PLATLIB OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
set(ELBOW_PYTHON_INSTALL_DIR ${ELBOW_PYTHON_PLATLIB} CACHE PATH "Where cmake --install puts the elbow package")
install(TARGETS elbow_python LIBRARY DESTINATION ${ELBOW_PYTHON_INSTALL_DIR}/elbow COMPONENT python)
install(FILES ${ELBOW_PY_SOURCES} DESTINATION ${ELBOW_PYTHON_INSTALL_DIR}/elbow COMPONENT python)

if(ELBOW_BUILD_TESTS)
  add_subdirectory(tests)
endif()
