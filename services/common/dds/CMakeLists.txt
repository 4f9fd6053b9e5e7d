# busride_dds: the vendor-neutral DDS transport with a Fast DDS 2.9 and a Cyclone DDS 0.10 backend,
# chosen at run time. Type support comes from idl/ (busride_idl_fastdds, busride_idl_cyclone).
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(OpenSSL REQUIRED)  # libcrypto: the per-run CA and certificates of --secure
find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)  # the generated network profiles
# Debian ships Cyclone's DDS Security plugins off the library path: they are named by full path.
find_file(BUSRIDE_CYCLONE_SECURITY_AUTH libdds_security_auth.so
          HINTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE})
if(BUSRIDE_CYCLONE_SECURITY_AUTH)
  get_filename_component(BUSRIDE_CYCLONE_SECURITY_DIR "${BUSRIDE_CYCLONE_SECURITY_AUTH}" DIRECTORY)
else()
  set(BUSRIDE_CYCLONE_SECURITY_DIR "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian")
endif()

add_library(busride_dds STATIC src/transport.cpp src/fastdds_backend.cpp src/cyclone_backend.cpp src/ping.cpp
  src/loopback_bind.cpp src/network.cpp src/security.cpp)
target_include_directories(busride_dds PUBLIC include PRIVATE src)
target_link_libraries(busride_dds PUBLIC busride_common Threads::Threads
                      PRIVATE busride_config_proto busride_idl_fastdds busride_idl_cyclone fastrtps fastcdr CycloneDDS::ddsc OpenSSL::Crypto PkgConfig::TINYXML2 ${CMAKE_DL_LIBS})
# The shipped loopback-only profiles (a participant without an explicit profile always uses them)
# and the network profiles are under common::config_dir(): dds/ and networks/.
target_compile_definitions(busride_dds PRIVATE
  BUSRIDE_CYCLONE_SECURITY_DIR="${BUSRIDE_CYCLONE_SECURITY_DIR}")
busride_warnings(busride_dds)
