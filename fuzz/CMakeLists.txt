# libFuzzer harnesses: clang only, configured by scripts/fuzz.sh (`make fuzz`).
# The torch-free core is built with coverage instrumentation and ASan + UBSan (the top-level
# CMakeLists adds those flags when AUTOWPT_FUZZ is on); each harness links libFuzzer's main.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "AUTOWPT_FUZZ needs clang (CXX=clang++); scripts/fuzz.sh configures it")
endif()

# The two config readers are torch-free sources of the neural part.
add_library(autowpt_fuzz_configs STATIC
  ${PROJECT_SOURCE_DIR}/src/neural/ModelConfig.cpp
  ${PROJECT_SOURCE_DIR}/src/neural/training/TrainingConfig.cpp)
target_include_directories(autowpt_fuzz_configs PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(autowpt_fuzz_configs PUBLIC autowpt_core)

function(autowpt_fuzzer name source format)
  add_executable(${name} ${source})
  target_compile_definitions(${name} PRIVATE AUTOWPT_FUZZ_FORMAT=${format}
    AUTOWPT_FUZZ_SCENARIO="${PROJECT_SOURCE_DIR}/tests/data/good/small.json")
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE autowpt_core autowpt_fuzz_configs)
endfunction()

autowpt_fuzzer(fuzz_scenario_json FuzzScenario.cpp 1)
autowpt_fuzzer(fuzz_geojson FuzzScenario.cpp 2)
autowpt_fuzzer(fuzz_cvrplib FuzzScenario.cpp 3)
autowpt_fuzzer(fuzz_plan_json FuzzPlanJson.cpp 0)
autowpt_fuzzer(fuzz_model_config FuzzConfig.cpp 1)
autowpt_fuzzer(fuzz_training_config FuzzConfig.cpp 2)
