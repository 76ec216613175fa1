cmake_minimum_required(VERSION 3.25)
project(rpbc VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(RPBC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RPBC_BUILD_TESTS "Build the Catch2 test suite" ON)
option(RPBC_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; implies ASan + UBSan)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED CONFIG)
find_package(valijson REQUIRED CONFIG)
find_package(SUNDIALS 6.4 REQUIRED CONFIG COMPONENTS cvode nvecserial sunmatrixdense sunlinsoldense)
find_package(NLopt REQUIRED CONFIG HINTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx)
find_package(CLI11 2.1 REQUIRED CONFIG)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic)
# No a·b + c contracted into a fused multiply-add on targets that have one: the evaluation
# paths that claim the same bits as their reference routes (reference/fourier_bank.hpp, the
# base products in model/dynamics.hpp) rely on every product being rounded on its own.
add_compile_options(-ffp-contract=off)
if(RPBC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RPBC_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(RPBC_SANITIZE)
  # GCC's -Wmaybe-uninitialized gives false positives inside libstdc++ (std::regex) once the
  # sanitizers instrument the code; the Release build keeps the warning.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
                      -Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
endif()

# The JSON Schemas in schemas/ are the single description of every file format: they are
# compiled into the library so that validation, `rpbc schema` and the docs agree.
file(GLOB RPBC_SCHEMAS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/schemas/*.schema.json)
set(RPBC_EMBEDDED_SCHEMAS ${CMAKE_BINARY_DIR}/generated/embedded_schemas.cpp)
add_custom_command(
  OUTPUT ${RPBC_EMBEDDED_SCHEMAS}
  COMMAND ${CMAKE_COMMAND} -DOUT=${RPBC_EMBEDDED_SCHEMAS} -DSCHEMA_DIR=${CMAKE_SOURCE_DIR}/schemas
          -P ${CMAKE_SOURCE_DIR}/cmake/embed_schemas.cmake
  DEPENDS ${RPBC_SCHEMAS} ${CMAKE_SOURCE_DIR}/cmake/embed_schemas.cmake
  COMMENT "Embedding JSON Schemas")

set(RPBC_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/rpbc/version.hpp)
add_custom_target(rpbc_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${RPBC_VERSION_HEADER}
          -DPROJECT_VERSION=${PROJECT_VERSION} -DCMAKE_CXX_COMPILER_ID=${CMAKE_CXX_COMPILER_ID}
          -DCMAKE_CXX_COMPILER_VERSION=${CMAKE_CXX_COMPILER_VERSION}
          -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE} -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${RPBC_VERSION_HEADER}
  COMMENT "Recording the git commit")

file(GLOB_RECURSE RPBC_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/lib/*.cpp)
add_library(rpbc_core STATIC ${RPBC_LIB_SOURCES} ${RPBC_EMBEDDED_SCHEMAS})
target_include_directories(rpbc_core PUBLIC ${CMAKE_SOURCE_DIR}/lib ${CMAKE_BINARY_DIR}/generated)
add_dependencies(rpbc_core rpbc_version)
target_link_libraries(rpbc_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json valijson
  SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
  NLopt::nlopt_cxx Threads::Threads OpenSSL::Crypto)

file(GLOB RPBC_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/app/*.cpp)
add_executable(rpbc ${RPBC_APP_SOURCES})
target_link_libraries(rpbc PRIVATE rpbc_core CLI11::CLI11)

file(GLOB RPBC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
foreach(src ${RPBC_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE rpbc_core)
endforeach()

if(RPBC_BUILD_TESTS)
  find_package(Catch2 2.13 REQUIRED CONFIG)
  include(CTest)
  include(Catch)
  file(GLOB RPBC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
  add_executable(rpbc_tests ${RPBC_TEST_SOURCES})
  target_link_libraries(rpbc_tests PRIVATE rpbc_core Catch2::Catch2)
  target_include_directories(rpbc_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_compile_definitions(rpbc_tests PRIVATE
    RPBC_SOURCE_DIR="${CMAKE_SOURCE_DIR}" RPBC_BINARY="$<TARGET_FILE:rpbc>")
  add_dependencies(rpbc_tests rpbc)
  catch_discover_tests(rpbc_tests EXTRA_ARGS -w NoTests)
endif()

if(RPBC_FUZZ)
  file(GLOB RPBC_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_*.cpp)
  foreach(src ${RPBC_FUZZ_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE rpbc_core)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    target_compile_definitions(${name} PRIVATE RPBC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  endforeach()
endif()

if(RPBC_BUILD_TESTS)
  # The field reference in docs/ is generated from the schemas: fail when it is stale.
  add_test(NAME "docs: field references match the schemas"
           COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/schema_docs.py --check)
  add_test(NAME "scripts: the report scripts refuse unusable inputs with exit 2, no traceback"
           COMMAND bash ${CMAKE_SOURCE_DIR}/tests/report_scripts_inputs.sh
                   ${CMAKE_BINARY_DIR}/report_scripts_inputs)
  # The study scripts pass the command line what the main job needs; a guard added to the CLI
  # once refused one of their sweeps and stopped the main job. The whole main job runs here on
  # small budgets (tests/main_job_smoke.sh: every study script, every report and figure); it
  # needs the Release build's speed, so it runs in Release only.
  if(NOT RPBC_SANITIZE AND CMAKE_BUILD_TYPE STREQUAL "Release")
    add_test(NAME "scripts: the main job runs end to end on small budgets, every report written"
             COMMAND bash ${CMAKE_SOURCE_DIR}/tests/main_job_smoke.sh ${CMAKE_BINARY_DIR}
                     ${CMAKE_BINARY_DIR}/main_job_smoke)
    set_tests_properties("scripts: the main job runs end to end on small budgets, every report written"
      PROPERTIES TIMEOUT 900)
  endif()
endif()
