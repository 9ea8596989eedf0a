# The eqbench Python package (docs/python.md) and the Python-optimizer plugin (docs/plugins.md,
# "A Python optimizer in ten minutes"). Both sit on the harness's floor: they use what the CLI
# uses, and nothing below them includes a Python header.

# What both expose to Python: numpy arrays in and out, and an sdk::Objective as a batch callable.
add_library(eqbench_python_bindings INTERFACE)
target_include_directories(eqbench_python_bindings INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eqbench_python_bindings INTERFACE eqbench::sdk pybind11::headers)

# build/python/eqbench: the package, importable with PYTHONPATH=build/python.
set(EQBENCH_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "The build tree's Python package folder")
set(package_files eqbench/__init__.py eqbench/env.py)
pybind11_add_module(eqbench_python_core MODULE NO_EXTRAS module/module.cpp)
set_target_properties(eqbench_python_core PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${EQBENCH_PYTHON_DIR}/eqbench$<0:>)
target_link_libraries(eqbench_python_core PRIVATE eqbench_python_bindings eqbench_runner eqbench_latent eqbench_rl_common)
# rl_common's window features need no LibTorch (training.cpp): keep libtorch out of the module.
target_link_options(eqbench_python_core PRIVATE LINKER:--as-needed)
set(copied_files)
foreach(file ${package_files})
  add_custom_command(OUTPUT ${EQBENCH_PYTHON_DIR}/${file}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${file} ${EQBENCH_PYTHON_DIR}/${file}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${file})
  list(APPEND copied_files ${EQBENCH_PYTHON_DIR}/${file})
endforeach()
add_custom_target(eqbench_python ALL DEPENDS ${copied_files} eqbench_python_core)

# `cmake --install build [--prefix P]` puts the package in P/lib/python3/dist-packages/eqbench (on
# Debian's sys.path for P = /usr/local; else PYTHONPATH=P/lib/python3/dist-packages).
set(EQBENCH_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where cmake --install puts the eqbench Python package, relative to the prefix")
install(TARGETS eqbench_python_core LIBRARY DESTINATION ${EQBENCH_PYTHON_INSTALL_DIR}/eqbench COMPONENT python)
install(FILES ${package_files} DESTINATION ${EQBENCH_PYTHON_INSTALL_DIR}/eqbench COMPONENT python)

# The plugin `python`: a Python optimizer (a script and a class) run in its trial's worker.
eqbench_add_plugin(NAME python SOURCES plugin/python_plugin.cpp LIBS eqbench_python_bindings pybind11::embed ${CMAKE_DL_LIBS})
