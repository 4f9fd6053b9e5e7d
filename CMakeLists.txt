cmake_minimum_required(VERSION 3.25)
project(busride VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BUSRIDE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BUSRIDE_BUILD_TESTS "Build the test suite" ON)
option(BUSRIDE_BUILD_BENCHMARKS "Build the benchmarks" ON)
# Fuzzing build (scripts/fuzz.sh, clang only): every library instrumented for libFuzzer's
# coverage and for ASan + UBSan; the fuzz targets in tests/fuzz link libFuzzer.
option(BUSRIDE_FUZZ "Build the fuzz targets with libFuzzer (clang)" OFF)

# Warnings apply to our own targets only (generated DDS/protobuf code is compiled separately).
set(BUSRIDE_WARNINGS -Wall -Wextra)
if(BUSRIDE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(BUSRIDE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BUSRIDE_FUZZ needs clang (libFuzzer): configure with CMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Protobuf REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)  # the JSON the busride commands print
find_package(NLopt CONFIG REQUIRED)  # busride optimize and calibrate (libnlopt-cxx-dev)
# SUNDIALS 6.4 (Debian 12) ships CMake config files.
find_package(SUNDIALS REQUIRED COMPONENTS cvode nvecserial sunlinsoldense sunmatrixdense)

set(BUSRIDE_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(BUSRIDE_CONFIG_DIR ${CMAKE_CURRENT_SOURCE_DIR}/configs)
# Reference values the tests compare against, with their sources: tests/data/README.md.
set(BUSRIDE_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/tests/data)
# `cmake --install` (scripts/setup.sh: /usr/local): bin/busride and the shipped configs, where an
# installed busride finds them from any folder (busride/common/config_dir.hpp).
include(GNUInstallDirs)
set(BUSRIDE_INSTALL_CONFIG_DIR ${CMAKE_INSTALL_DATADIR}/busride/configs)
install(DIRECTORY configs/ DESTINATION ${BUSRIDE_INSTALL_CONFIG_DIR}
        PATTERN CMakeLists.txt EXCLUDE)
# `busride --version`: the commit this build was configured from ("unknown" without git). Each
# commit or checkout touches the git folder's logs/HEAD, which reconfigures.
set(BUSRIDE_GIT_DESCRIBE unknown)
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --abbrev=12
                  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                  OUTPUT_VARIABLE git_describe RESULT_VARIABLE git_rc
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(git_rc EQUAL 0 AND git_describe)
    set(BUSRIDE_GIT_DESCRIBE ${git_describe})
    execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --path-format=absolute --git-path logs/HEAD
                    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                    OUTPUT_VARIABLE git_log_head OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(git_log_head AND EXISTS ${git_log_head})
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${git_log_head})
    endif()
  endif()
endif()

# busride_warnings(target): the project-wide warning set on one of our own targets.
function(busride_warnings target)
  target_compile_options(${target} PRIVATE ${BUSRIDE_WARNINGS})
endfunction()

# busride_service_parts(NAME STAGE src... [STAGE_LINKS ...] COMPONENT src... [COMPONENT_LINKS ...])
# in services/<name>/: the stage library busride_NAME_stage (stage/: the component's step
# function; no DDS) and the process adapter busride_NAME_component (component/: that stage on DDS,
# run inside the component host). The LINKS lists take PUBLIC/PRIVATE keywords.
function(busride_service_parts name)
  cmake_parse_arguments(P "" "" "STAGE;STAGE_LINKS;COMPONENT;COMPONENT_LINKS" ${ARGN})
  add_library(busride_${name}_stage STATIC ${P_STAGE})
  target_include_directories(busride_${name}_stage PUBLIC stage/include)
  target_link_libraries(busride_${name}_stage ${P_STAGE_LINKS})
  busride_warnings(busride_${name}_stage)
  add_library(busride_${name}_component STATIC ${P_COMPONENT})
  target_include_directories(busride_${name}_component PUBLIC component/include)
  target_link_libraries(busride_${name}_component
    PUBLIC busride_${name}_stage busride_component_host ${P_COMPONENT_LINKS})
  busride_warnings(busride_${name}_component)
endfunction()

add_subdirectory(configs)
add_subdirectory(services)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/idl/CMakeLists.txt)
  add_subdirectory(idl)
endif()
add_subdirectory(orchestrator)

if(BUSRIDE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
