# busride_vehicle: vehicle models as data (bodies, springs, dampers, anti-roll bars), their
# assembly into M, C, K, G, modal analysis and the time-domain simulator. No DDS here.
add_library(busride_vehicle STATIC
  src/vehicle_model.cpp
  src/seat_layout.cpp
  src/vehicle_simulator.cpp)
target_include_directories(busride_vehicle PUBLIC include)
# protobuf_generate writes the headers under configs/schema/ of the build tree; make
# "vehicle.pb.h" resolvable whether or not busride_config_proto exports that folder.
target_include_directories(busride_vehicle PUBLIC ${CMAKE_BINARY_DIR}/configs/schema)
target_link_libraries(busride_vehicle PUBLIC busride_linear busride_common busride_config_proto
                                             Eigen3::Eigen)
target_compile_definitions(busride_vehicle PRIVATE BUSRIDE_CONFIG_DIR="${BUSRIDE_CONFIG_DIR}")
busride_warnings(busride_vehicle)

# The stage (stage/): the step function that `busride simulate` and the process both call.
add_library(busride_vehicle_stage STATIC stage/src/vehicle_stage.cpp)
target_include_directories(busride_vehicle_stage PUBLIC stage/include)
target_link_libraries(busride_vehicle_stage PUBLIC busride_vehicle busride_scenario Eigen3::Eigen)
busride_warnings(busride_vehicle_stage)

# The process adapter (component/): `busride component vehicle`, the stage on DDS.
add_library(busride_vehicle_component STATIC component/src/vehicle_component.cpp)
target_include_directories(busride_vehicle_component PUBLIC component/include)
target_link_libraries(busride_vehicle_component PUBLIC busride_vehicle_stage busride_component_host)
busride_warnings(busride_vehicle_component)
