# autowpt_neural: ATOM in LibTorch (environment, encoder, decoder, decoding, model files).
# Only this library and its tests include torch headers; a precompiled header keeps the
# translation units quick.
add_library(autowpt_neural
  ModelConfig.cpp
  Environment.cpp
  AtomModel.cpp
  Decoding.cpp
  ModelFile.cpp
  NeuralPlanner.cpp
)
target_include_directories(autowpt_neural PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(autowpt_neural PUBLIC autowpt_core ${TORCH_LIBRARIES} PRIVATE autowpt_warnings)
target_precompile_headers(autowpt_neural PRIVATE <torch/torch.h>)
