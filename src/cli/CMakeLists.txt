add_executable(autowpt
  main.cpp
  Commands.cpp
)
target_link_libraries(autowpt PRIVATE autowpt_core CLI11::CLI11 autowpt_warnings)
target_include_directories(autowpt PRIVATE ${PROJECT_SOURCE_DIR}/src)
if(AUTOWPT_WITH_TORCH)
  target_link_libraries(autowpt PRIVATE autowpt_neural)
  target_compile_definitions(autowpt PRIVATE AUTOWPT_HAVE_TORCH=1)
endif()
