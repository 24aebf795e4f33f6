# A program outside surf4 that uses its installed package (cmake/install_test/test_package.cmake
# configures, builds and runs it against a moved install).
cmake_minimum_required(VERSION 3.25)
project(surf4_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(surf4 0.1 REQUIRED CONFIG)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE surf4::core surf4::gl)
