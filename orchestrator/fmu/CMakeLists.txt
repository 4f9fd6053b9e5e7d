# FMU export (issue 26): busride's models as FMI 2.0 co-simulation FMUs.
#   busride_fmu_slave   the model behind the FMI calls, from resolved data (no protobuf, no DDS)
#   busride_fmu_runtime the FMU's shared library (fmi2* functions), copied into every FMU as
#                       binaries/linux64/<modelIdentifier>.so
#   busride_fmu_export  resolves a scenario, writes modelDescription.xml and zips the FMU
add_library(busride_fmu_slave STATIC src/model_data.cpp src/fmu_stages.cpp src/slave.cpp)
target_include_directories(busride_fmu_slave PUBLIC include)
target_link_libraries(busride_fmu_slave PUBLIC busride_stage busride_linear busride_evaluator
                                               Eigen3::Eigen)
busride_warnings(busride_fmu_slave)

# Self-contained: busride's static libraries and SUNDIALS' (PIC) inside; only libc, libm,
# libstdc++ and libgcc_s outside. --as-needed drops the protobuf the common library lists for
# its configuration readers, which the FMU does not reach; -z defs proves nothing is left open.
add_library(busride_fmu_runtime MODULE src/fmi2_runtime.cpp)
set_target_properties(busride_fmu_runtime PROPERTIES PREFIX "" OUTPUT_NAME busride_fmu
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(busride_fmu_runtime PRIVATE ${BUSRIDE_SOURCE_DIR}/services/occupant/include)
# SUNDIALS' static archives (Debian builds them PIC) ahead of the shared ones the linear library
# names: the FMU takes CVODE inside.
set(fmu_sundials_static "")
foreach(part cvode nvecserial sunlinsoldense sunmatrixdense)
  find_library(BUSRIDE_SUNDIALS_${part}_STATIC NAMES libsundials_${part}.a REQUIRED)
  list(APPEND fmu_sundials_static ${BUSRIDE_SUNDIALS_${part}_STATIC})
endforeach()
target_link_libraries(busride_fmu_runtime PRIVATE busride_fmu_slave busride_linear ${fmu_sundials_static})
target_link_options(busride_fmu_runtime PRIVATE -Wl,--as-needed -Wl,-z,defs
                    -Wl,--exclude-libs,ALL)
busride_warnings(busride_fmu_runtime)
install(TARGETS busride_fmu_runtime LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/busride)

find_package(PkgConfig REQUIRED)
pkg_check_modules(FMU_LIBZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(FMU_TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
add_library(busride_fmu_export STATIC src/export.cpp)
target_include_directories(busride_fmu_export PUBLIC include)
target_link_libraries(busride_fmu_export PUBLIC busride_fmu_slave busride_orchestration
                      PRIVATE PkgConfig::FMU_LIBZIP PkgConfig::FMU_TINYXML2)
file(RELATIVE_PATH BUSRIDE_INSTALLED_FMU_RUNTIME
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/busride/busride_fmu.so)
target_compile_definitions(busride_fmu_export PRIVATE
  BUSRIDE_BUILD_FMU_RUNTIME="$<TARGET_FILE:busride_fmu_runtime>"
  BUSRIDE_INSTALLED_FMU_RUNTIME="${BUSRIDE_INSTALLED_FMU_RUNTIME}"
  BUSRIDE_VERSION="${PROJECT_VERSION}" BUSRIDE_GIT_DESCRIBE="${BUSRIDE_GIT_DESCRIBE}")
add_dependencies(busride_fmu_export busride_fmu_runtime)
busride_warnings(busride_fmu_export)
