# A program that uses an installed mot3d the way the README says: find_package(mot3d), mot3d::mot3d.
cmake_minimum_required(VERSION 3.20)
project(mot3d_consumer LANGUAGES CXX)
find_package(mot3d REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE mot3d::mot3d)
