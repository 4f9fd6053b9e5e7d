# Design parameters by path, `busride optimize` and `busride calibrate` (issue 28).
foreach(name parameters optimize calibrate)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.cpp)
    busride_test(test_optim_${name} SOURCES test_${name}.cpp ../farm/test_util.cpp
      LIBS busride_orchestration)
    target_include_directories(test_optim_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../farm)
    add_dependencies(test_optim_${name} busride)
  endif()
endforeach()
# The same evaluations through the DDS executor (component processes per scenario).
busride_test(test_optim_optimize_dds DDS SOURCES test_optimize_dds.cpp ../farm/test_util.cpp
  LIBS busride_orchestration)
target_include_directories(test_optim_optimize_dds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../farm)
target_link_libraries(test_optim_optimize_dds PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_optim_optimize_dds busride)
