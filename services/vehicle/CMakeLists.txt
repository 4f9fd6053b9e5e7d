# busride_vehicle: vehicle models as data (bodies, springs, dampers, anti-roll bars), their
# assembly into M, C, K, G, modal analysis and the time-domain simulator. No DDS here.
add_library(busride_vehicle STATIC
  src/config_dir.cpp
  src/vehicle_model.cpp
  src/seat_layout.cpp
  src/vehicle_simulator.cpp
  # The FE body, one job a file: the body data, the ccx deck, running ccx, parsing its output,
  # the modal reduction, the modes file; the FRFs (the only part that needs vehicle_model).
  src/fe_body.cpp
  src/fe_deck.cpp
  src/fe_ccx_run.cpp
  src/ccx_parse.cpp
  src/fe_reduction.cpp
  src/fe_modes_io.cpp
  src/fe_frf.cpp)
target_include_directories(busride_vehicle PUBLIC include)
# protobuf_generate writes the headers under configs/schema/ of the build tree; make
# "vehicle.pb.h" resolvable whether or not busride_config_proto exports that folder.
target_include_directories(busride_vehicle PUBLIC ${CMAKE_BINARY_DIR}/configs/schema)
target_link_libraries(busride_vehicle PUBLIC busride_linear busride_common busride_config_proto
                                             Eigen3::Eigen)
# UMFPACK (libsuitesparse-dev) for the direct harmonic solution of CalculiX's matrices.
find_path(UMFPACK_INCLUDE_DIR umfpack.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(UMFPACK_LIBRARY umfpack REQUIRED)
target_include_directories(busride_vehicle PRIVATE ${UMFPACK_INCLUDE_DIR})
target_link_libraries(busride_vehicle PRIVATE ${UMFPACK_LIBRARY})
busride_warnings(busride_vehicle)

busride_service_parts(vehicle
  STAGE stage/src/vehicle_stage.cpp STAGE_LINKS PUBLIC busride_vehicle busride_stage busride_scenario Eigen3::Eigen
  COMPONENT component/src/vehicle_component.cpp)
