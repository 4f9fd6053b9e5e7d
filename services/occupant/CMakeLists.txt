# Seat-occupant models (data-defined lumped models) and the one-seat simulator. No DDS here.
add_library(busride_occupant STATIC
  src/biodynamic_response.cpp
  src/lumped_model.cpp
  src/occupant_model.cpp
  src/occupant_simulator.cpp
  src/fmu_model.cpp)
target_include_directories(busride_occupant PUBLIC include)
# FMUs: unpacked with libzip, described by tinyxml2, loaded with dlopen (Debian's libraries).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
target_link_libraries(busride_occupant PUBLIC busride_linear busride_common
  PRIVATE busride_config_proto fmt::fmt PkgConfig::LIBZIP PkgConfig::TINYXML2 ${CMAKE_DL_LIBS})
busride_warnings(busride_occupant)
# protobuf_generate writes "occupant.pb.h" under <build>/configs/schema.
target_include_directories(busride_occupant PRIVATE ${CMAKE_BINARY_DIR}/configs/schema)

busride_service_parts(occupant
  STAGE stage/src/occupant_stage.cpp STAGE_LINKS PUBLIC busride_occupant busride_stage busride_scenario
  COMPONENT component/src/occupant_component.cpp)
