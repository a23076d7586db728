# autowpt_core: the torch-free core (system model, scenario and plan types, verifier, file
# formats, generator, classical planners, maps). It builds and tests in seconds.
add_library(autowpt_core
  system/EnergyModel.cpp
  system/Geodesy.cpp
  system/InputError.cpp
  system/Scenario.cpp
  system/ProblemData.cpp
  system/Plan.cpp
  system/Verifier.cpp
  geometry/Zones.cpp
  geometry/ClearPaths.cpp
  geometry/FlightDistances.cpp
  io/JsonFields.cpp
  io/FileText.cpp
  os/ChildProcess.cpp
  os/FileLock.cpp
  io/ScenarioJson.cpp
  io/GeoJson.cpp
  io/Cvrplib.cpp
  io/ScenarioLoader.cpp
  io/PlanJson.cpp
  io/Timeline.cpp
  io/QgcPlan.cpp
  generate/Presets.cpp
  generate/Generator.cpp
  heuristics/NearestNeighbour.cpp
  heuristics/Savings.cpp
  search/SearchData.cpp
  search/SearchSolution.cpp
  search/LocalSearch.cpp
  search/Improver.cpp
  search/Split.cpp
  environment/RowEnvironment.cpp
  environment/BatchEnvironment.cpp
  heuristics/SolverRegistry.cpp
  planning/DecodeOptions.cpp
  planning/Solvers.cpp
  planning/Pipeline.cpp
  stats/Statistics.cpp
  render/MapRenderer.cpp
  render/LineChart.cpp
)
target_include_directories(autowpt_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(autowpt_core
  PUBLIC nlohmann_json::nlohmann_json fmt::fmt Boost::headers Threads::Threads
  PRIVATE PkgConfig::CAIRO autowpt_warnings)
# Linked into the neural plugin (a shared module) as well as the executable.
set_target_properties(autowpt_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
# sqrt never sees a negative argument in the search's distance loops, so it needs no errno, and
# without it those loops vectorise (bit-identical: IEEE square roots round the same either way).
set_source_files_properties(search/LocalSearch.cpp geometry/ClearPaths.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
