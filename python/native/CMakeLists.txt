# autowpt._autowpt, the extension module of the Python package (python/autowpt, beside this folder): the torch-free
# core, with the neural planners through the same plugin the CLI loads on demand, so that
# `import autowpt` does not load LibTorch.
pybind11_add_module(autowpt_python MODULE NO_EXTRAS
  Module.cpp
  ScenarioBindings.cpp
  PlanBindings.cpp
  EnvBindings.cpp
)
target_include_directories(autowpt_python PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(autowpt_python PRIVATE autowpt_core autowpt_neural_loader autowpt_warnings)
target_compile_definitions(autowpt_python PRIVATE AUTOWPT_VERSION="${PROJECT_VERSION}")
set(AUTOWPT_PYTHON_PACKAGE "${CMAKE_BINARY_DIR}/python/autowpt")
set_target_properties(autowpt_python PROPERTIES OUTPUT_NAME _autowpt LIBRARY_OUTPUT_DIRECTORY "${AUTOWPT_PYTHON_PACKAGE}"
                                                CXX_VISIBILITY_PRESET hidden)
# The package's Python files and type stubs beside the module, so PYTHONPATH=build/python imports the build tree.
file(GLOB AUTOWPT_PYTHON_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/python/autowpt/*.py"
     "${PROJECT_SOURCE_DIR}/python/autowpt/*.pyi" "${PROJECT_SOURCE_DIR}/python/autowpt/py.typed")
set(copied)
foreach(source ${AUTOWPT_PYTHON_SOURCES})
  get_filename_component(name ${source} NAME)
  add_custom_command(OUTPUT "${AUTOWPT_PYTHON_PACKAGE}/${name}"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "${source}" "${AUTOWPT_PYTHON_PACKAGE}/${name}" DEPENDS "${source}")
  list(APPEND copied "${AUTOWPT_PYTHON_PACKAGE}/${name}")
endforeach()
add_custom_target(autowpt_python_sources ALL DEPENDS ${copied})
add_dependencies(autowpt_python autowpt_python_sources autowpt_shipped_model)
if(AUTOWPT_WITH_TORCH)
  add_dependencies(autowpt_python autowpt_neural_plugin)
endif()
install(TARGETS autowpt_python LIBRARY DESTINATION lib/python3/dist-packages/autowpt)
install(FILES ${AUTOWPT_PYTHON_SOURCES} DESTINATION lib/python3/dist-packages/autowpt)
