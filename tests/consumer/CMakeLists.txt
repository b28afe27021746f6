# A stand-alone downstream project: proves the installed package is usable.
cmake_minimum_required(VERSION 3.23)
project(regolith_consumer LANGUAGES CXX)
find_package(regolith CONFIG REQUIRED)
add_executable(regolith_consumer main.cpp)
target_link_libraries(regolith_consumer PRIVATE regolith::regolith)
