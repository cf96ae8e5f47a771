# A project outside innik's tree that uses the installed package: what a
# user's CMakeLists.txt needs (tests/consumer_test.cmake builds it in CI).
cmake_minimum_required(VERSION 3.20)
project(innik_consumer LANGUAGES CXX)

find_package(innik 0.1 REQUIRED)

add_executable(innik_consumer main.cpp)
target_link_libraries(innik_consumer PRIVATE innik::innik)
