# The Python API (python/): the option SURF4_BUILD_PYTHON, on by default when pybind11,
# Python 3's headers and NumPy are all found; without them the rest builds as before.
# The interpreter is the first of `python3` on PATH and the system's /usr/bin/python3 that
# imports NumPy (a PATH may put a version manager's python3 without NumPy first); give
# -DPython3_EXECUTABLE=... to choose another.
if(NOT DEFINED Python3_EXECUTABLE)
  find_program(surf4_path_python3 NAMES python3 NO_CACHE)
  foreach(candidate IN ITEMS ${surf4_path_python3} /usr/bin/python3)
    if(EXISTS "${candidate}")
      execute_process(COMMAND "${candidate}" -c "import numpy" RESULT_VARIABLE numpy_missing OUTPUT_QUIET ERROR_QUIET)
      if(numpy_missing EQUAL 0)
        set(Python3_EXECUTABLE "${candidate}" CACHE FILEPATH "The Python interpreter of the Python API (python/)")
        break()
      endif()
    endif()
  endforeach()
endif()
find_package(Python3 3.8 QUIET COMPONENTS Interpreter Development.Module NumPy)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(Python3_FOUND AND pybind11_FOUND)
  set(surf4_python_found ON)
else()
  set(surf4_python_found OFF)
endif()
# A sanitizer build's extension could only be imported by an interpreter started with the
# sanitizer runtime preloaded: off by default there.
if(SURF4_SANITIZE)
  set(surf4_python_default OFF)
else()
  set(surf4_python_default ${surf4_python_found})
endif()
option(SURF4_BUILD_PYTHON "Build the Python module surf4 (python/; needs pybind11, Python 3 headers, NumPy)"
       ${surf4_python_default})
set(surf4_python_missing "pybind11 (pybind11-dev), Python 3's headers (python3-dev) or NumPy (python3-numpy) is missing")
if(NOT surf4_python_found)
  message(STATUS "surf4: the Python API is not built: ${surf4_python_missing}")
  set(SURF4_BUILD_PYTHON OFF)
elseif(NOT SURF4_BUILD_PYTHON)
  message(STATUS "surf4: the Python API is off (SURF4_BUILD_PYTHON=OFF; the default in sanitizer builds)")
else()
  message(STATUS "surf4: the Python API is built for ${Python3_EXECUTABLE} (Python ${Python3_VERSION}, "
                 "NumPy ${Python3_NumPy_VERSION}, pybind11 ${pybind11_VERSION})")
endif()
