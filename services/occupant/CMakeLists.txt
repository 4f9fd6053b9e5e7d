# Seat-occupant models (data-defined lumped models) and the one-seat simulator. No DDS here.
add_library(busride_occupant STATIC
  src/lumped_model.cpp
  src/occupant_model.cpp
  src/occupant_simulator.cpp)
target_include_directories(busride_occupant PUBLIC include)
target_link_libraries(busride_occupant PUBLIC busride_linear busride_common
  PRIVATE busride_config_proto)
# Where bare model names are looked up unless BUSRIDE_CONFIG_DIR is set at run time.
target_compile_definitions(busride_occupant PRIVATE
  BUSRIDE_OCCUPANT_CONFIG_DIR="${BUSRIDE_CONFIG_DIR}")
busride_warnings(busride_occupant)
# protobuf_generate writes "occupant.pb.h" under <build>/configs/schema.
target_include_directories(busride_occupant PRIVATE ${CMAKE_BINARY_DIR}/configs/schema)

# The stage (stage/): the step function that `busride simulate` and the process both call.
add_library(busride_occupant_stage STATIC stage/src/occupant_stage.cpp)
target_include_directories(busride_occupant_stage PUBLIC stage/include)
target_link_libraries(busride_occupant_stage PUBLIC busride_occupant busride_scenario)
busride_warnings(busride_occupant_stage)

# The process adapter (component/): `busride component occupant`, the stage on DDS.
add_library(busride_occupant_component STATIC component/src/occupant_component.cpp)
target_include_directories(busride_occupant_component PUBLIC component/include)
target_link_libraries(busride_occupant_component PUBLIC busride_occupant_stage busride_component_host)
busride_warnings(busride_occupant_component)
