busride_test(test_occupant
  SOURCES test_occupant_model.cpp test_occupant_dynamics.cpp test_seat_end_stop.cpp
  LIBS busride_occupant busride_config_proto)
target_include_directories(test_occupant PRIVATE ${CMAKE_BINARY_DIR}/configs/schema)

# FMUs as occupant models (test FMUs built from C source in fmu/).
add_subdirectory(fmu)
busride_test(test_fmu_occupant SOURCES test_fmu_occupant.cpp LIBS busride_occupant)
target_compile_definitions(test_fmu_occupant PRIVATE BUSRIDE_TEST_FMU_DIR="${BUSRIDE_TEST_FMU_DIR}")
foreach(fmu source4dof source4dof_fails source4dof_fmi1 source4dof_fmi3 source4dof_me
            source4dof_no_force source4dof_no_mass)
  add_dependencies(test_fmu_occupant fmu_${fmu}_archive)
endforeach()
add_dependencies(test_fmu_occupant busride)
# The biodynamic-response tests read the model files' masses and links themselves (the protobuf
# spec), to check the response against an assembly of their own.
busride_test(test_biodynamic_response
  SOURCES test_biodynamic_response.cpp
  LIBS busride_occupant busride_config_proto busride_common)
target_include_directories(test_biodynamic_response PRIVATE ${CMAKE_BINARY_DIR}/configs/schema)
