busride_test(road_tests
  SOURCES test_profiles.cpp test_iso8608.cpp test_sampler.cpp test_config.cpp
          ${BUSRIDE_SOURCE_DIR}/orchestrator/cli/road_options.cpp
  LIBS busride_road CLI11::CLI11
  LABELS road)
target_include_directories(road_tests PRIVATE ${BUSRIDE_SOURCE_DIR}/orchestrator)
