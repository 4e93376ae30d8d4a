# A downstream project that uses an *installed* unirelo through find_package.
cmake_minimum_required(VERSION 3.16)
project(unirelo_consumer_find_package LANGUAGES CXX)
find_package(unirelo 0.1 REQUIRED)
add_executable(consumer ../main.cpp)
target_link_libraries(consumer PRIVATE unirelo::unirelo)
