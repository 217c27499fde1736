# SPDX-License-Identifier: AGPL-3.0-or-later
cmake_minimum_required(VERSION 3.20)
project(probebake VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(PROBEBAKE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PROBEBAKE_BUILD_APP "Build probebake_lib and the probebake executable (needs Embree, TetGen, OpenEXR, libpng, libjpeg, libwebp, tinygltf)" ON)
option(PROBEBAKE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(PROBEBAKE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings for our own targets only; never -ffast-math (docs/DESIGN.md "Determinism").
set(PROBEBAKE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

# formats/: the reader, writer and runtime that engines embed. C++ standard library only,
# permissive licence, never linked against TetGen, Embree or the image libraries.
add_subdirectory(formats)

if(PROBEBAKE_BUILD_APP)
  add_subdirectory(lib)
  add_subdirectory(apps)
endif()

if(PROBEBAKE_BUILD_TESTS AND PROBEBAKE_BUILD_APP)
  enable_testing()
  add_subdirectory(tests)
endif()
