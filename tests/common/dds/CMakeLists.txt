# The DDS transport on both vendors (real participants on loopback).
# test_dds_peer is a helper process (an echoing participant), not a test itself.
add_executable(test_dds_peer test_dds_peer.cpp)
busride_warnings(test_dds_peer)
target_link_libraries(test_dds_peer PRIVATE busride_dds)

# The transport's reader of serialized samples (internal to busride_dds), without participants.
busride_test(test_cdr_reader SOURCES test_cdr_reader.cpp)
target_include_directories(test_cdr_reader PRIVATE ${CMAKE_SOURCE_DIR}/services/common/dds/src)
busride_test(test_dds_transport DDS SOURCES test_dds_transport.cpp LIBS busride_dds)
target_compile_definitions(test_dds_transport PRIVATE BUSRIDE_DDS_PEER="$<TARGET_FILE:test_dds_peer>")
add_dependencies(test_dds_transport test_dds_peer)

busride_test(test_dds_network DDS SOURCES test_dds_network.cpp LIBS busride_dds)
target_compile_definitions(test_dds_network PRIVATE BUSRIDE_DDS_PEER="$<TARGET_FILE:test_dds_peer>")
add_dependencies(test_dds_network test_dds_peer)

# Without namespaces: every inet socket of a real `busride run` (both vendors) on 127.0.0.1.
busride_test(test_dds_loopback_sockets DDS SOURCES test_dds_loopback_sockets.cpp LIBS busride_dds)
add_dependencies(test_dds_loopback_sockets busride)
# DDS Security (issue 14). test_dds_intruder is a helper process: a participant outside a run
# that reads its topics and forges or injects samples with its run id.
add_executable(test_dds_intruder test_dds_intruder.cpp)
busride_warnings(test_dds_intruder)
target_link_libraries(test_dds_intruder PRIVATE busride_dds)
# REAL_TIME: the secure handshakes must finish inside each case's 4 s window; beside a CalculiX
# test on the other core the Fast DDS case once read nothing in it.
busride_test(test_dds_security DDS REAL_TIME SOURCES test_dds_security.cpp LIBS busride_dds)
target_compile_definitions(test_dds_security PRIVATE BUSRIDE_DDS_INTRUDER="$<TARGET_FILE:test_dds_intruder>")
add_dependencies(test_dds_security test_dds_intruder)
# The generated network-profile files, parsed back (no participant, no network).
find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
busride_test(test_dds_network_profile SOURCES test_dds_network_profile.cpp
             LIBS busride_dds PkgConfig::TINYXML2)
