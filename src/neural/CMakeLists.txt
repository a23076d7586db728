# autowpt_neural: ATOM in LibTorch (environment, encoder, decoder, decoding, model files).
# Only this library and its tests include torch headers; a precompiled header keeps the
# translation units quick.
add_library(autowpt_neural
  ModelConfig.cpp
  Environment.cpp
  AtomModel.cpp
  Decoding.cpp
  FastDecoder.cpp
  Memory.cpp
  ModelFile.cpp
  NeuralPlanner.cpp
  training/TrainingConfig.cpp
  training/Baselines.cpp
  training/Trainer.cpp
  training/Imitation.cpp
)
target_include_directories(autowpt_neural PUBLIC ${PROJECT_SOURCE_DIR}/src)
# The system BLAS (OpenBLAS via Debian's alternatives) for the CPU decoder's matrix–vector products.
find_library(AUTOWPT_BLAS_LIBRARY NAMES blas REQUIRED)
target_link_libraries(autowpt_neural PUBLIC autowpt_core ${TORCH_LIBRARIES} ${AUTOWPT_BLAS_LIBRARY} PRIVATE autowpt_warnings)
target_precompile_headers(autowpt_neural PRIVATE <torch/torch.h>)
set_target_properties(autowpt_neural PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The CLI loads this at run time, only for commands that need the neural part.
add_library(autowpt_neural_plugin MODULE NeuralPlugin.cpp)
target_link_libraries(autowpt_neural_plugin PRIVATE autowpt_neural autowpt_warnings)
set_target_properties(autowpt_neural_plugin PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/src/cli)
