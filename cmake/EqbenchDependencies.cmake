# Every dependency is a Debian 12 package (installed by scripts/setup.sh) found with find_package.
# Nothing is downloaded at build time and nothing is vendored.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(FFTW3 REQUIRED)            # cmake/FindFFTW3.cmake: Debian ships only pkg-config files
find_package(fmt REQUIRED)
if(EQBENCH_FUZZ)
  return()
endif()
find_package(Threads REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS filesystem)   # Boost.DLL is header-only on top of these
find_package(tomlplusplus REQUIRED)
find_package(OpenSSL REQUIRED)        # SHA-256 dataset checksums (sha256sum-compatible)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Cairo REQUIRED)            # cmake/FindCairo.cmake: eye pictures and plots as PNG
# gnuplot (Debian gnuplot-nox) is run, not linked: eqbench report looks for it on PATH when it draws
# the figures and says which it skipped when it is missing, so the build does not require it.
find_package(NLopt REQUIRED)
find_package(Ceres REQUIRED)
find_package(pagmo REQUIRED)
find_package(Torch 1.13 REQUIRED)
# The Python module and the Python-optimizer plugin (harness/python): Debian's interpreter, whose
# packages (python3-numpy, and python3-optuna and python3-torch for the examples) they use. A
# python3 earlier on PATH (pyenv's, a virtualenv's) has none of them: pass -DPython3_EXECUTABLE=...
# to use another. pybind11 then builds against the interpreter found here.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.10 REQUIRED COMPONENTS Interpreter Development.Module Development.Embed NumPy)
find_package(pybind11 2.6 CONFIG REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
