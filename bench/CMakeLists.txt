# Benchmarks: programs that print tables (quality against bench/data, speed medians).
# They are built with the project and run by hand or `make bench`; tests never time anything.
set(AUTOWPT_BENCH_DATA "${CMAKE_CURRENT_SOURCE_DIR}/data")  # scenarios, CVRPLIB files, reference figures

add_executable(bench_quality QualityBenchmark.cpp)
target_link_libraries(bench_quality PRIVATE autowpt_core autowpt_warnings)
target_compile_definitions(bench_quality PRIVATE AUTOWPT_BENCH_DATA="${AUTOWPT_BENCH_DATA}")

add_executable(bench_pipelines PipelineBenchmark.cpp)
target_link_libraries(bench_pipelines PRIVATE autowpt_core autowpt_warnings)

add_executable(bench_search_speed SearchSpeedBenchmark.cpp)
target_link_libraries(bench_search_speed PRIVATE autowpt_core autowpt_warnings)

add_executable(bench_cvrplib CvrplibBenchmark.cpp)
target_link_libraries(bench_cvrplib PRIVATE autowpt_core autowpt_warnings)
target_compile_definitions(bench_cvrplib PRIVATE AUTOWPT_BENCH_DATA="${AUTOWPT_BENCH_DATA}")

add_executable(bench_anytime AnytimeBenchmark.cpp)
target_link_libraries(bench_anytime PRIVATE autowpt_core autowpt_warnings)
target_compile_definitions(bench_anytime PRIVATE AUTOWPT_BENCH_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

add_executable(bench_environment EnvironmentBenchmark.cpp)
target_link_libraries(bench_environment PRIVATE autowpt_core autowpt_warnings)

add_executable(bench_clear_paths ClearPathsBenchmark.cpp)
target_link_libraries(bench_clear_paths PRIVATE autowpt_core autowpt_warnings)

add_executable(bench_zoned_planning ZonedPlanningBenchmark.cpp)
target_link_libraries(bench_zoned_planning PRIVATE autowpt_core autowpt_warnings)

add_executable(bench_scale ScaleBenchmark.cpp)
target_link_libraries(bench_scale PRIVATE autowpt_core autowpt_warnings)

if(AUTOWPT_WITH_TORCH)
  add_executable(bench_atom_speed AtomSpeedBenchmark.cpp)
  target_link_libraries(bench_atom_speed PRIVATE autowpt_neural autowpt_warnings)
endif()

if(AUTOWPT_WITH_TORCH)
  add_executable(bench_atom_quality AtomQualityBenchmark.cpp)
  target_link_libraries(bench_atom_quality PRIVATE autowpt_neural autowpt_warnings)
  target_compile_definitions(bench_atom_quality PRIVATE AUTOWPT_EVAL_SET="${CMAKE_CURRENT_SOURCE_DIR}/eval-set"
                             AUTOWPT_SHIPPED_MODEL="${PROJECT_SOURCE_DIR}/models/atom-paper/model.pt")
endif()

if(AUTOWPT_WITH_TORCH)
  add_executable(bench_training_speed TrainingSpeedBenchmark.cpp)
  target_link_libraries(bench_training_speed PRIVATE autowpt_neural autowpt_warnings)
endif()

if(AUTOWPT_WITH_TORCH)
  add_executable(bench_imitation_speed ImitationSpeedBenchmark.cpp)
  target_link_libraries(bench_imitation_speed PRIVATE autowpt_neural autowpt_warnings)
endif()
