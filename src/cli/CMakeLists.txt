# Finding and loading the neural plugin (and the shipped model): the CLI's and the Python module's.
add_library(autowpt_neural_loader STATIC NeuralLoader.cpp)
target_include_directories(autowpt_neural_loader PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(autowpt_neural_loader PUBLIC autowpt_core ${CMAKE_DL_LIBS} PRIVATE autowpt_warnings)
set_target_properties(autowpt_neural_loader PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(autowpt
  main.cpp
  Commands.cpp
  StopOnSignal.cpp
  ProgressLine.cpp
)
find_package(Threads REQUIRED)
target_link_libraries(autowpt PRIVATE autowpt_core autowpt_neural_loader CLI11::CLI11 Threads::Threads autowpt_warnings)
target_include_directories(autowpt PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(autowpt PRIVATE AUTOWPT_VERSION="${PROJECT_VERSION}")
# `plan --solver atom` without --model uses the trained model found relative to the executable,
# in ../share/autowpt/models/ — installed (PREFIX/bin → PREFIX/share) and in the build tree alike,
# where it is copied at build time (so no build-tree path is baked into the binary).
set(AUTOWPT_BUILD_MODELS "${CMAKE_CURRENT_BINARY_DIR}/../share/autowpt/models")
add_custom_command(OUTPUT "${AUTOWPT_BUILD_MODELS}/atom-paper.pt"
  COMMAND ${CMAKE_COMMAND} -E copy_if_different "${PROJECT_SOURCE_DIR}/models/atom-paper/model.pt" "${AUTOWPT_BUILD_MODELS}/atom-paper.pt"
  DEPENDS "${PROJECT_SOURCE_DIR}/models/atom-paper/model.pt")
add_custom_target(autowpt_shipped_model ALL DEPENDS "${AUTOWPT_BUILD_MODELS}/atom-paper.pt")
add_dependencies(autowpt autowpt_shipped_model)
install(TARGETS autowpt RUNTIME DESTINATION bin)
install(FILES "${PROJECT_SOURCE_DIR}/models/atom-paper/model.pt" DESTINATION share/autowpt/models RENAME atom-paper.pt)
if(AUTOWPT_WITH_TORCH)
  # The neural part is a plugin loaded on demand (see NeuralLoader.cpp); the CLI itself
  # does not link LibTorch.
  add_dependencies(autowpt autowpt_neural_plugin)
  install(TARGETS autowpt_neural_plugin LIBRARY DESTINATION lib/autowpt)
  target_compile_definitions(autowpt PRIVATE AUTOWPT_HAVE_TORCH=1)
  target_compile_definitions(autowpt_neural_loader PRIVATE AUTOWPT_HAVE_TORCH=1)
endif()
