# autowpt_neural: the neural designers in LibTorch: the environment, the policies (encoders,
# decoders, attention kinds), decoding strategies, training, model files.
# Only this library and its tests include torch headers; a precompiled header keeps the
# translation units quick.
add_library(autowpt_neural
  ModelConfig.cpp
  environment/Environment.cpp
  policies/Policy.cpp
  policies/attention/Attention.cpp
  policies/attention/Msa.cpp
  policies/attention/Luong.cpp
  policies/attention/Area.cpp
  policies/attention/Additive.cpp
  policies/attention/AdditiveRow.cpp
  policies/encoders/Pooling.cpp
  policies/encoders/GraphTransformer.cpp
  policies/encoders/MessagePassing.cpp
  policies/encoders/LinearEmbedding.cpp
  policies/decoders/Trajectory.cpp
  policies/decoders/Pointer.cpp
  decoding/BatchedDecoder.cpp
  decoding/DecodeSession.cpp
  decoding/Decoding.cpp
  decoding/FastDecoder.cpp
  Device.cpp
  Memory.cpp
  ModelFile.cpp
  NeuralPlanner.cpp
  training/TrainingConfig.cpp
  training/Baselines.cpp
  training/Trainer.cpp
  training/RlBatch.cpp
  training/ImitationPool.cpp
  training/TrainingReport.cpp
  training/Checkpoint.cpp
  training/Evaluation.cpp
  training/Distributed.cpp
  training/Imitation.cpp
  experiments/Experiment.cpp
  experiments/ExperimentReport.cpp
  experiments/PaperClaims.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/PaperClaimsText.cpp
)
target_include_directories(autowpt_neural PUBLIC ${PROJECT_SOURCE_DIR}/src)
# The system BLAS (OpenBLAS via Debian's alternatives) for the CPU decoder's matrix–vector products.
find_library(AUTOWPT_BLAS_LIBRARY NAMES blas REQUIRED)
target_link_libraries(autowpt_neural PUBLIC autowpt_core ${TORCH_LIBRARIES} ${AUTOWPT_BLAS_LIBRARY} PRIVATE autowpt_warnings)
target_precompile_headers(autowpt_neural PRIVATE <torch/torch.h>)
# The additive kernel's vectorised tanhf (AdditiveRow.cpp): fast-math for that file alone, which
# includes no LibTorch header and so skips the precompiled one.
set_source_files_properties(policies/attention/AdditiveRow.cpp PROPERTIES
  SKIP_PRECOMPILE_HEADERS ON COMPILE_OPTIONS "-ffast-math;-fopenmp-simd")
set_target_properties(autowpt_neural PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Data-parallel training: LibTorch's c10d with Gloo. Its header needs gloo's headers
# (Debian: libgloo-dev) and USE_C10D_GLOO, which Debian's LibTorch was built with.
# PyTorch's own LibTorch (pip) has Gloo inside libtorch_cpu and ships no gloo headers: there
# the headers come from elsewhere (scripts/cuda-prefix.sh) and AUTOWPT_LINK_GLOO is OFF.
find_path(AUTOWPT_GLOO_INCLUDE gloo/algorithm.h REQUIRED)
set_source_files_properties(training/Distributed.cpp PROPERTIES COMPILE_DEFINITIONS USE_C10D_GLOO SKIP_PRECOMPILE_HEADERS ON)
target_include_directories(autowpt_neural PRIVATE ${AUTOWPT_GLOO_INCLUDE})
option(AUTOWPT_LINK_GLOO "Link libgloo (Debian's LibTorch has it apart; PyTorch's has it inside)" ON)
if(AUTOWPT_LINK_GLOO)
  find_library(AUTOWPT_GLOO_LIBRARY NAMES gloo REQUIRED)
  target_link_libraries(autowpt_neural PRIVATE ${AUTOWPT_GLOO_LIBRARY})
endif()
# NCCL for CUDA ranks: only with a CUDA LibTorch built with it (not Debian's); untested here.
option(AUTOWPT_WITH_NCCL "Data-parallel training over NCCL (needs a CUDA LibTorch with NCCL)" OFF)
if(AUTOWPT_WITH_NCCL)
  set_property(SOURCE training/Distributed.cpp APPEND PROPERTY COMPILE_DEFINITIONS AUTOWPT_WITH_NCCL USE_C10D_NCCL)
endif()

# The CLI loads this at run time, only for commands that need the neural part.
add_library(autowpt_neural_plugin MODULE NeuralPlugin.cpp)
target_link_libraries(autowpt_neural_plugin PRIVATE autowpt_neural autowpt_warnings)
set_target_properties(autowpt_neural_plugin PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/src/cli)
# One translation unit per few sources: each LibTorch unit costs ~20 s here even with the
# precompiled header, most of it template instantiation that sources of one unit share.
option(AUTOWPT_NEURAL_UNITY "Compile the neural library as a few unity units (a faster first build)" ON)
if(AUTOWPT_NEURAL_UNITY)
  set_target_properties(autowpt_neural PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 7)
endif()
# The paper's claims, a data file built into the program (a configure step again when it changes).
file(READ experiments/paper-claims.json AUTOWPT_PAPER_CLAIMS)
configure_file(experiments/PaperClaimsText.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/PaperClaimsText.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS experiments/paper-claims.json)
# Experiments record the commit of the source they were built from (provenance.json).
set_property(SOURCE experiments/Experiment.cpp APPEND PROPERTY COMPILE_DEFINITIONS AUTOWPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
