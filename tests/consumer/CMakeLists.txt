# A project outside libspine that uses the installed package.
cmake_minimum_required(VERSION 3.22)
project(libspine_consumer C CXX)
find_package(libspine REQUIRED)
add_executable(consumer consumer.cc)
target_link_libraries(consumer PRIVATE libspine::libspine)
