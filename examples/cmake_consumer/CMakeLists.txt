# A program built against an installed sepsim (cmake --install BUILD --prefix PREFIX):
#   cmake -S examples/cmake_consumer -B build/consumer -DCMAKE_PREFIX_PATH=PREFIX
cmake_minimum_required(VERSION 3.25)
project(sepsim_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(sepsim REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE sepsim::sepsim)
