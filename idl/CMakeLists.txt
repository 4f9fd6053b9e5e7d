# Type support for both DDS vendors, generated at build time from the ONE file busride.idl:
#   busride_idl_fastdds  fastddsgen -> C++ (busride.h, busridePubSubTypes.h) in fastdds/
#   busride_idl_cyclone  idlc -t    -> C   (busride.h, busride.c) in cyclone/, no type information
# The two outputs share file names, so each lives in its own folder and each backend includes one.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(CycloneDDS REQUIRED)
find_program(BUSRIDE_FASTDDSGEN fastddsgen REQUIRED)
find_program(BUSRIDE_IDLC idlc REQUIRED)

set(busride_idl ${CMAKE_CURRENT_SOURCE_DIR}/busride.idl)

set(fast_dir ${CMAKE_CURRENT_BINARY_DIR}/fastdds)
set(fast_out ${fast_dir}/busride.cxx ${fast_dir}/busride.h ${fast_dir}/busridePubSubTypes.cxx
             ${fast_dir}/busridePubSubTypes.h)
add_custom_command(
  OUTPUT ${fast_out}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${fast_dir}
  # No -typeobject: type objects stay off for interoperability (docs/dds.md#interoperability).
  COMMAND ${BUSRIDE_FASTDDSGEN} -replace -d ${fast_dir} ${busride_idl}
  DEPENDS ${busride_idl}
  COMMENT "fastddsgen busride.idl"
  VERBATIM)
add_library(busride_idl_fastdds STATIC ${fast_dir}/busride.cxx ${fast_dir}/busridePubSubTypes.cxx)
target_include_directories(busride_idl_fastdds PUBLIC ${CMAKE_CURRENT_BINARY_DIR})  # "fastdds/busridePubSubTypes.h"
target_link_libraries(busride_idl_fastdds PUBLIC fastrtps fastcdr)

set(cyc_dir ${CMAKE_CURRENT_BINARY_DIR}/cyclone)
add_custom_command(
  OUTPUT ${cyc_dir}/busride.c ${cyc_dir}/busride.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${cyc_dir}
  COMMAND ${BUSRIDE_IDLC} -t -o ${cyc_dir} ${busride_idl}
  DEPENDS ${busride_idl}
  COMMENT "idlc busride.idl"
  VERBATIM)
add_library(busride_idl_cyclone STATIC ${cyc_dir}/busride.c)
target_include_directories(busride_idl_cyclone PUBLIC ${CMAKE_CURRENT_BINARY_DIR})  # "cyclone/busride.h"
target_link_libraries(busride_idl_cyclone PUBLIC CycloneDDS::ddsc)
