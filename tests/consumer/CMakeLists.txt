# SPDX-License-Identifier: MIT
# A tiny engine-side consumer, built against an *installed* probebake (find_package), linking
# only the formats library. tests/consumer_test.sh installs, configures, builds and runs it.
cmake_minimum_required(VERSION 3.20)
project(probebake_consumer LANGUAGES CXX)
find_package(probebake 1.2 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE probebake::formats)
