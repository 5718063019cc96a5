cmake_minimum_required(VERSION 3.25)
project(hubot VERSION 0.1.0 DESCRIPTION "Human-robot collaboration for robotic surgery" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

find_program(HUBOT_CCACHE ccache)
if(HUBOT_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${HUBOT_CCACHE})
endif()

option(HUBOT_WERROR "Treat warnings as errors" OFF)
option(HUBOT_BUILD_TESTS "Build the tests" ON)
option(HUBOT_BUILD_BENCHMARKS "Build the benchmarks" ON)
# The learning algorithms are dense linear algebra: with AVX2 and FMA Eigen runs them about
# 1.5x faster than with the x86-64 baseline (SSE2). HUBOT_ARCH is the -march for every Hubot
# target: x86-64-v3 (AVX2, FMA; Intel since 2013, AMD since 2015) when this machine has it.
# Every target gets the same flag because Eigen's alignment, and so its ABI, follows it: code
# that links Hubot's libraries and passes Eigen objects must be built with the same -march.
include(CheckCXXSourceRuns)
check_cxx_source_runs("int main() { return __builtin_cpu_supports(\"avx2\") && __builtin_cpu_supports(\"fma\") ? 0 : 1; }"
                      HUBOT_HOST_HAS_X86_64_V3)
if(HUBOT_HOST_HAS_X86_64_V3)
  set(HUBOT_ARCH "x86-64-v3" CACHE STRING "-march for Hubot's code (empty: the compiler's default)")
else()
  set(HUBOT_ARCH "" CACHE STRING "-march for Hubot's code (empty: the compiler's default)")
endif()
if(HUBOT_ARCH)
  add_compile_options(-march=${HUBOT_ARCH})
endif()

# Sanitizer builds (scripts/sanitize.sh): "thread", or "address,undefined"; each in a build
# folder of its own.
set(HUBOT_SANITIZE "" CACHE STRING "Sanitizers for Hubot's code: thread, or address,undefined (empty: none)")
if(HUBOT_SANITIZE)
  add_compile_options(-fsanitize=${HUBOT_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${HUBOT_SANITIZE})
  if(HUBOT_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(HUBOT_COMPONENT_DIR ${CMAKE_BINARY_DIR}/lib/hubot/components)
set(CMAKE_BUILD_RPATH ${CMAKE_BINARY_DIR}/lib)

find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

# Warnings for Hubot's own code (generated code is built without them).
add_library(hubot_warnings INTERFACE)
target_compile_options(hubot_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(HUBOT_WERROR)
  target_compile_options(hubot_warnings INTERFACE -Werror)
endif()

include(cmake/Hubot.cmake)

if(HUBOT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # The ecosystem's official clients from npm (tests/npm: the MCAP reader, the Foxglove WebSocket
  # client, the OMG IDL decoder, Foxglove's schemas), installed by one fixture, `npm_clients`.
  set(HUBOT_NPM_DIR ${CMAKE_BINARY_DIR}/npm)
  add_test(NAME install_npm_clients COMMAND sh ${PROJECT_SOURCE_DIR}/tests/npm/install.sh ${HUBOT_NPM_DIR})
  set_tests_properties(install_npm_clients PROPERTIES FIXTURES_SETUP npm_clients TIMEOUT 900)
endif()

# The layers, bottom up (docs/architecture.md): no folder includes a header of a folder
# above it (checked by the layer_order test).
add_subdirectory(core)        # header-only basics every layer may use
add_subdirectory(idl)         # message types and their machinery
add_subdirectory(runtime)     # the component runtime (DDS) and its test harness
add_subdirectory(libs)        # pure C++/Eigen libraries (no DDS)
add_subdirectory(components)  # the plugins: thin adapters on the libraries
add_subdirectory(cli)         # the hubot application

if(HUBOT_BUILD_TESTS)
  add_subdirectory(tests)     # the whole system through the hubot application
endif()
if(HUBOT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
