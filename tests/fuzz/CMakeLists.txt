# Fuzz targets of the parsers a user or a device feeds (issue 14): each is one
# LLVMFuzzerTestOneInput with its seed corpus in corpus/<target>/. With BUSRIDE_FUZZ=ON (clang,
# scripts/fuzz.sh) they link libFuzzer; otherwise they link replay_main.cpp, and CTest replays
# the committed corpus (seeds and every crasher found, kept there) through each: in the plain
# build and, from scripts/sanitize.sh, under AddressSanitizer + UBSan.
add_library(busride_fuzz_support STATIC fuzz_support.cpp)
target_include_directories(busride_fuzz_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
busride_warnings(busride_fuzz_support)

set(BUSRIDE_FUZZ_TARGETS "")
# busride_fuzz_target(name SOURCES... LIBS... [CORPUS dir]) — CORPUS defaults to corpus/<name>.
function(busride_fuzz_target name)
  cmake_parse_arguments(F "" "CORPUS" "SOURCES;LIBS" ${ARGN})
  if(NOT F_CORPUS)
    set(F_CORPUS ${name})
  endif()
  add_executable(${name} ${F_SOURCES})
  busride_warnings(${name})
  target_link_libraries(${name} PRIVATE busride_fuzz_support ${F_LIBS})
  if(BUSRIDE_FUZZ)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(${name} PRIVATE replay_main.cpp)
    add_test(NAME fuzz_corpus_${name}
             COMMAND ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${F_CORPUS})
    set_tests_properties(fuzz_corpus_${name} PROPERTIES LABELS fuzz
                         ENVIRONMENT "BUSRIDE_CONFIG_DIR=${BUSRIDE_CONFIG_DIR}")
  endif()
  set(BUSRIDE_FUZZ_TARGETS ${BUSRIDE_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

busride_fuzz_target(fuzz_acceleration_csv SOURCES fuzz_acceleration_csv.cpp LIBS busride_evaluator)
busride_fuzz_target(fuzz_config_text SOURCES fuzz_config.cpp
  LIBS busride_vehicle busride_road busride_occupant)
busride_fuzz_target(fuzz_config_json SOURCES fuzz_config.cpp
  LIBS busride_vehicle busride_road busride_occupant)
target_compile_definitions(fuzz_config_json PRIVATE BUSRIDE_FUZZ_JSON)
busride_fuzz_target(fuzz_sensor_stream SOURCES fuzz_sensor_stream.cpp LIBS busride_sensors)
busride_fuzz_target(fuzz_model_description SOURCES fuzz_model_description.cpp
  LIBS busride_occupant)
busride_fuzz_target(fuzz_run_setup SOURCES fuzz_run_setup.cpp LIBS busride_scenario)
# scripts/fuzz.sh and scripts/sanitize.sh build this one target to get them all.
add_custom_target(busride_fuzz_targets DEPENDS ${BUSRIDE_FUZZ_TARGETS})
