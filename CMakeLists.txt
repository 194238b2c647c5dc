cmake_minimum_required(VERSION 3.25)
project(ubsrl VERSION 0.1.0 LANGUAGES CXX)

# ---- options ---------------------------------------------------------------------------
option(UBSRL_NATIVE "Generate code for this CPU (-march=native -mtune=generic); OFF = x86-64-v3" ON)
set(UBSRL_SANITIZE "" CACHE STRING "Sanitizers: '' (none), 'address' (address+undefined) or 'thread'")
set_property(CACHE UBSRL_SANITIZE PROPERTY STRINGS "" address thread)
option(UBSRL_BUILD_BENCHMARKS "Build the benchmark binaries (never run by ctest)" ON)
option(UBSRL_BUILD_TESTS "Build the Catch2 test suite" ON)
set(UBSRL_SCENARIOS "" CACHE STRING "Build only these scenarios (;-list); empty = all")
string(REPLACE ";" "|" UBSRL_SCENARIOS_REGEX "${UBSRL_SCENARIOS}")
option(UBSRL_WERROR "Treat warnings in ubsrl's own code as errors" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

# Code generation. GCC 12 tunes -march=native as znver3 on this Zen 5 host, which costs
# Eigen ~26% (build notes, pitfall 4): keep the ISA, take generic tuning.
if(UBSRL_NATIVE)
  add_compile_options(-march=native -mtune=generic)
else()
  add_compile_options(-march=x86-64-v3)
endif()

if(UBSRL_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(UBSRL_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT UBSRL_SANITIZE STREQUAL "")
  message(FATAL_ERROR "UBSRL_SANITIZE must be '', 'address' or 'thread', not '${UBSRL_SANITIZE}'")
endif()

# ---- dependencies (Debian 12 packages; see deploy/setup.sh) -----------------------------
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(Eigen3 3.3 CONFIG REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(absl CONFIG REQUIRED)
# oneDNN: bf16 matrix products (common/nn/bf16_gemm.h); its CPU runtime is OpenMP.
find_package(dnnl CONFIG REQUIRED)
find_package(OpenMP REQUIRED)
# CLI11: the `ubsrl` tool's subcommands and their flags (server/tool/).
find_package(CLI11 2 CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
find_package(ZLIB REQUIRED)
if(UBSRL_BUILD_BENCHMARKS)
  # Google Benchmark: the micro-benchmarks (replay sampling, sum-tree, GEMM wrapper).
  find_package(benchmark CONFIG REQUIRED)
endif()

# Warnings for our own targets only (generated and third-party code stay quiet).
add_library(ubsrl_warnings INTERFACE)
target_compile_options(ubsrl_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wno-missing-field-initializers)
if(UBSRL_WERROR)
  target_compile_options(ubsrl_warnings INTERFACE -Werror)
endif()

include(cmake/ubsrl_helpers.cmake)

if(UBSRL_BUILD_TESTS)
  find_package(Catch2 2 CONFIG REQUIRED)
  include(CTest)
  include(Catch)
endif()

add_subdirectory(proto)
add_subdirectory(common)
add_subdirectory(sim)
add_subdirectory(server)
add_subdirectory(actors)
if(UBSRL_BUILD_TESTS)
  add_subdirectory(tests)
endif()
