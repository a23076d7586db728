include(GoogleTest)

# Torch-free tests: the core library and the CLI. They also run under AddressSanitizer and
# UBSan in the build-asan tree (make test).
add_executable(autowpt_core_tests
  core/EnergyModelTest.cpp
  core/ScenarioValidationTest.cpp
  core/VerifierTest.cpp
  core/GeodesyTest.cpp
  core/PropertyTest.cpp
  core/StatisticsTest.cpp
  core/BatchEnvironmentTest.cpp
  core/ZonesTest.cpp
  core/ClearPathsTest.cpp
  core/FlightDistancesTest.cpp
  core/NoFlyZonesTest.cpp
  io/ScenarioJsonTest.cpp
  io/GeoJsonTest.cpp
  io/CvrplibTest.cpp
  io/PlanJsonTest.cpp
  io/QgcPlanTest.cpp
  io/TimelineTest.cpp
  generate/GeneratorTest.cpp
  heuristics/NearestNeighbourTest.cpp
  heuristics/SavingsTest.cpp
  search/LocalSearchTest.cpp
  search/SplitTest.cpp
  planning/PipelineTest.cpp
  os/FileLockTest.cpp
  os/ChildProcessTest.cpp
  render/MapRendererTest.cpp
  render/LineChartTest.cpp
  bench/BenchOptionsTest.cpp
)
target_include_directories(autowpt_core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/bench)
target_link_libraries(autowpt_core_tests PRIVATE autowpt_core GTest::gtest_main PkgConfig::CAIRO autowpt_warnings)
target_compile_definitions(autowpt_core_tests PRIVATE AUTOWPT_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  AUTOWPT_BENCH_DATA="${PROJECT_SOURCE_DIR}/bench/data")
gtest_discover_tests(autowpt_core_tests PROPERTIES LABELS "core" DISCOVERY_TIMEOUT 60)

# Tests that run the autowpt executable as a user would.
add_executable(autowpt_cli_tests
  cli/BadInputTest.cpp
  cli/EndToEndTest.cpp
  cli/OutputSafetyTest.cpp
  cli/MissionExportTest.cpp
  cli/UsageEdgeCasesTest.cpp
  cli/DefaultPipelineTest.cpp
)
target_include_directories(autowpt_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(autowpt_cli_tests PRIVATE autowpt_core GTest::gtest_main autowpt_warnings)
target_compile_definitions(autowpt_cli_tests PRIVATE
  AUTOWPT_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  AUTOWPT_BINARY="$<TARGET_FILE:autowpt>"
  AUTOWPT_BUILD_DIR="${CMAKE_BINARY_DIR}"
  AUTOWPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(autowpt_cli_tests autowpt)
if(AUTOWPT_WITH_TORCH)
  target_compile_definitions(autowpt_cli_tests PRIVATE AUTOWPT_HAVE_TORCH=1)
endif()
gtest_discover_tests(autowpt_cli_tests PROPERTIES LABELS "cli;badinput" DISCOVERY_TIMEOUT 60
                     ENVIRONMENT "OPENBLAS_NUM_THREADS=1;OMP_NUM_THREADS=1")

if(AUTOWPT_WITH_TORCH)
  add_executable(autowpt_neural_tests neural/AtomTest.cpp neural/TrainingTest.cpp neural/DesignerTest.cpp neural/ExperimentTest.cpp
                 neural/PropertyTest.cpp neural/DistributedTrainingTest.cpp neural/DeviceTest.cpp)
  target_include_directories(autowpt_neural_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(autowpt_neural_tests PRIVATE autowpt_neural GTest::gtest_main autowpt_warnings)
  target_compile_definitions(autowpt_neural_tests PRIVATE AUTOWPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             AUTOWPT_BINARY="$<TARGET_FILE:autowpt>")
  add_dependencies(autowpt_neural_tests autowpt autowpt_neural_plugin)
  # One compute thread each: ctest runs tests side by side on two cores, and two OpenBLAS
  # pools on two cores thrash (docs/benchmarks.md, "What moves a timing").
  gtest_discover_tests(autowpt_neural_tests PROPERTIES LABELS "neural" DISCOVERY_TIMEOUT 120
                       ENVIRONMENT "OPENBLAS_NUM_THREADS=1;OMP_NUM_THREADS=1")
  # lab/experiments.sh, the documented rerun of one cell, on a smoke experiment.
  add_test(NAME lab.rerun_cell COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lab/rerun_cell.sh ${PROJECT_SOURCE_DIR} $<TARGET_FILE:autowpt>)
  set_tests_properties(lab.rerun_cell PROPERTIES LABELS "neural" TIMEOUT 600)
endif()

# The Python package (tests/python, pytest), against the CLI and the verifier; the examples'
# short modes run inside it.
if(TARGET autowpt_python)
  add_test(NAME python COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python PROPERTIES LABELS "python" TIMEOUT 900 ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;AUTOWPT_BINARY=$<TARGET_FILE:autowpt>;AUTOWPT_SOURCE_DIR=${PROJECT_SOURCE_DIR};OPENBLAS_NUM_THREADS=1")
endif()

# The repository itself: nothing tracked refers to a path outside it, and the tracked tree stays
# under 40 MB (tests/repository/check_repository.py). Debian's python3, whatever PATH holds.
find_program(AUTOWPT_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT AUTOWPT_SYSTEM_PYTHON)
  find_program(AUTOWPT_SYSTEM_PYTHON NAMES python3)
endif()
if(AUTOWPT_SYSTEM_PYTHON)
  add_test(NAME repository.self_test COMMAND ${AUTOWPT_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/repository/check_repository.py --self-test)
  add_test(NAME repository.stands_alone_and_small COMMAND ${AUTOWPT_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/repository/check_repository.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(repository.self_test repository.stands_alone_and_small PROPERTIES LABELS "repository")
endif()
