# Road profiles and wheel-input sampling (no DDS).
add_library(busride_road STATIC src/profiles.cpp src/iso8608.cpp src/road_model.cpp src/sampler.cpp)
target_include_directories(busride_road PUBLIC include)
target_link_libraries(busride_road PUBLIC busride_common busride_config_proto Eigen3::Eigen)
busride_warnings(busride_road)
# protobuf_generate places the headers under <build>/configs/schema; make "road.pb.h" resolve
# whichever of the two folders holds it.
target_include_directories(busride_road PUBLIC ${CMAKE_BINARY_DIR}/configs/schema)

# The road needs the vehicle's tyre positions: the orchestrator ships them (run_setup.proto).
busride_service_parts(road
  STAGE stage/src/road_stage.cpp STAGE_LINKS PUBLIC busride_road busride_stage busride_scenario Eigen3::Eigen
  COMPONENT component/src/road_component.cpp)
