# find_package(deepcut COMPONENTS ${COMPONENTS}) and nothing else: configuring fails, naming
# the component, when one is missing.
cmake_minimum_required(VERSION 3.25)
project(deepcut_find_components LANGUAGES CXX)
find_package(deepcut CONFIG REQUIRED COMPONENTS ${COMPONENTS})
