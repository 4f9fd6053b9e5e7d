# busride_scenario: what a scenario is and how a distributed run of it is laid out (the text of
# the ScenarioAssignment, the components, the endpoint counts). No DDS, no physics.
add_library(busride_scenario STATIC src/scenario.cpp src/scenario_config.cpp src/run_setup.cpp)
target_include_directories(busride_scenario PUBLIC include)
target_link_libraries(busride_scenario PUBLIC busride_common busride_linear busride_config_proto
                      PRIVATE busride_stage)
busride_warnings(busride_scenario)
