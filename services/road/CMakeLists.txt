# Road profiles and wheel-input sampling (no DDS).
add_library(busride_road STATIC src/profiles.cpp src/iso8608.cpp src/road_model.cpp src/sampler.cpp)
target_include_directories(busride_road PUBLIC include)
target_link_libraries(busride_road PUBLIC busride_common busride_config_proto Eigen3::Eigen)
busride_warnings(busride_road)
# protobuf_generate places the headers under <build>/configs/schema; make "road.pb.h" resolve
# whichever of the two folders holds it.
target_include_directories(busride_road PUBLIC ${CMAKE_BINARY_DIR}/configs/schema)

# The stage (stage/): the step function that `busride simulate` and the process both call.
add_library(busride_road_stage STATIC stage/src/road_stage.cpp)
target_include_directories(busride_road_stage PUBLIC stage/include)
target_link_libraries(busride_road_stage PUBLIC busride_road busride_scenario Eigen3::Eigen)
busride_warnings(busride_road_stage)

# The process adapter (component/): `busride component road`, the stage on DDS.
add_library(busride_road_component STATIC component/src/road_component.cpp)
target_include_directories(busride_road_component PUBLIC component/include)
target_link_libraries(busride_road_component PUBLIC busride_road_stage busride_component_host PRIVATE busride_vehicle)
busride_warnings(busride_road_component)
