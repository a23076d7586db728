add_executable(autowpt
  main.cpp
  Commands.cpp
  NeuralLoader.cpp
)
target_link_libraries(autowpt PRIVATE autowpt_core CLI11::CLI11 autowpt_warnings)
target_include_directories(autowpt PRIVATE ${PROJECT_SOURCE_DIR}/src)
# `plan --solver atom` without --model uses the trained model of the source tree.
target_compile_definitions(autowpt PRIVATE AUTOWPT_SHIPPED_MODEL="${PROJECT_SOURCE_DIR}/models/atom-paper.pt")
if(AUTOWPT_WITH_TORCH)
  # The neural part is a plugin loaded on demand (see NeuralLoader.cpp); the CLI itself
  # does not link LibTorch.
  add_dependencies(autowpt autowpt_neural_plugin)
  target_compile_definitions(autowpt PRIVATE AUTOWPT_HAVE_TORCH=1)
  target_link_libraries(autowpt PRIVATE ${CMAKE_DL_LIBS})
endif()
